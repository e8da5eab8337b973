// The lane centre from the usable lane lines: both -> their mean; one -> that line shifted by half the remembered
// lane width (degraded); none -> lane lost. Remembers the last plausible measured width.
#pragma once

#include <cstdint>

#include "latctl/core/lane_polynomial.hpp"

namespace latctl::core {

enum class CentreSource : std::uint8_t { kBoth, kLeftOnly, kRightOnly, kNone };

struct CentreLine {
  CentreSource source = CentreSource::kNone;
  LanePolynomial poly;
  bool inconsistent = false;  // both lines usable but their spacing is not a plausible lane width
};

class CentreLineEstimator {
 public:
  CentreLineEstimator() noexcept = default;
  CentreLineEstimator(double default_width_m, double min_width_m, double max_width_m) noexcept;

  // Back to the default width (a new drive, or a new configuration).
  void reset() noexcept { width_m_ = default_width_m_; }

  // left / right: null when that line is not usable this cycle. Both lines are in the current vehicle frame.
  [[nodiscard]] CentreLine update(const LanePolynomial* left, const LanePolynomial* right) noexcept;

  [[nodiscard]] double lane_width_m() const noexcept { return width_m_; }

 private:
  double default_width_m_ = 3.6;
  double min_width_m_ = 2.0;
  double max_width_m_ = 6.0;
  double width_m_ = 3.6;
};

}  // namespace latctl::core
