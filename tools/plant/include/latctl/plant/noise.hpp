// Seeded noise whose values are fixed by this code alone: std::mt19937_64 (its output sequence is specified by the
// C++ standard) feeding our own uniform and Gaussian transforms (std::normal_distribution's algorithm is
// implementation-defined, so its samples could change with the standard library).
#pragma once

#include <cstdint>
#include <random>

namespace latctl::plant {

// Independent stream ids, so that adding a sensor never shifts the noise another one sees.
enum class NoiseStream : std::uint64_t { kCamera = 1, kMotionSensor = 2 };

// SplitMix64 finaliser: spreads (seed, stream) into well-separated engine seeds.
[[nodiscard]] std::uint64_t mix_seed(std::uint64_t seed, NoiseStream stream) noexcept;

class Noise {
 public:
  Noise(std::uint64_t seed, NoiseStream stream);

  // Uniform on (0, 1): 53 random bits, offset by half a unit so that 0 never occurs (log() below needs that).
  [[nodiscard]] double uniform();
  // Standard normal by the Box-Muller transform; the second value of each pair is kept for the next call.
  [[nodiscard]] double gaussian();
  // mean + std * N(0, 1); std == 0 returns mean exactly and draws nothing.
  [[nodiscard]] double gaussian(double mean, double std);

 private:
  std::mt19937_64 engine_;
  bool have_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace latctl::plant
