// The vehicle TOML file every tool and the firmware read: [vehicle], [lqr], and the sections later layers own.
#pragma once

#include <array>
#include <cmath>
#include <string>

#include <toml++/toml.h>

#include "latctl/config/toml_section.hpp"
#include "latctl/core/controller_params.hpp"
#include "latctl/core/vehicle.hpp"

namespace latctl::config {

enum class Discretization { kZoh, kTustin };

[[nodiscard]] const char* to_string(Discretization d) noexcept;

// Bounds of [lqr] (the reader refuses values outside them, naming the key): a sample period of 0.1 ms to 1 s,
// weights (every q, r and R(v) over the grid) in [1e-6, 1e8], a speed schedule exponent of at most 12 and a grid
// up to 100 m/s. The solver's own checks, and the firmware's check of the table it makes (core/gain_check.hpp),
// come on top.
inline constexpr double kLqrMinPeriod_s = 1e-4;
inline constexpr double kLqrMaxPeriod_s = 1.0;
inline constexpr double kLqrMinWeight = 1e-6;
inline constexpr double kLqrMaxWeight = 1e8;
inline constexpr double kLqrMaxSpeedExponent = 12.0;
inline constexpr double kLqrMaxSpeed_mps = 100.0;

// Offline LQR design settings ([lqr]); used by the gain-table generator, never on board.
struct LqrSettings {
  double period_s = 0.01;
  std::array<double, 4> q{1.0, 1.0, 1.0, 1.0};  // weights on e_d, e_d_dot, e_phi, e_phi_dot
  double r = 10.0;
  // Optional speed schedule R(v) = r * (1 + (v / r_reference_speed_mps)^r_speed_exponent). Smooth in v (no
  // max(1, .) kink) so the Hermite table keeps its accuracy; 0 (the key absent) = constant R = r.
  double r_speed_exponent = 0.0;
  double r_reference_speed_mps = 0.0;  // > 0 whenever r_speed_exponent > 0
  double speed_min_mps = 1.0;
  double speed_max_mps = 40.0;
  double speed_step_mps = 0.25;
  Discretization discretization = Discretization::kZoh;

  [[nodiscard]] bool r_scheduled() const noexcept { return r_speed_exponent > 0.0; }
  // The input weight the table is designed with at this speed.
  [[nodiscard]] double r_at(double speed_mps) const noexcept {
    return r_scheduled() ? r * (1.0 + std::pow(speed_mps / r_reference_speed_mps, r_speed_exponent)) : r;
  }
};

// Entries of the [lqr] speed grid: speed_min_mps + i * speed_step_mps up to speed_max_mps, plus speed_max_mps
// itself when the step does not divide the range (up to rounding). Needs 0 < min < max and step > 0.
[[nodiscard]] double lqr_grid_entry_count(const LqrSettings& s) noexcept;

struct VehicleFile {
  std::string path;
  std::string name;
  core::VehicleParams vehicle;
  LqrSettings lqr;
  core::ControllerParams controller;  // [controller]; the documented defaults when the section is absent
  // Whole parsed document, so that sections owned by other layers (e.g. [plant] for the simulator) can be
  // validated by their owners with TomlSection against the same file name.
  toml::table root;
};

// Parses and validates the file. Throws ConfigError naming the file, key and value on any problem.
[[nodiscard]] VehicleFile load_vehicle_file(const std::string& path);

// The sections of [vehicle]/[lqr] alone, for callers that already hold a parsed table.
[[nodiscard]] core::VehicleParams parse_vehicle_section(const TomlSection& s, std::string* name_out);
[[nodiscard]] LqrSettings parse_lqr_section(const TomlSection& s);

}  // namespace latctl::config
