// Offline LQR design: discretisation, a full-precision DARE solver with checks, and the speed grid of gains.
// Runs on the development machine (gaingen, tests, simulation set-up), never in the 100 Hz loop.
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "latctl/config/vehicle_file.hpp"
#include "latctl/core/gain_table.hpp"
#include "latctl/core/model.hpp"
#include "latctl/core/types.hpp"

namespace latctl::lqr {

// A solve that did not converge or failed a check; the message names the speed.
struct LqrError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct DiscreteModel {
  core::Mat4 ad;
  core::Vec4 bd;  // input = front-wheel angle
};

// ZOH: exp([[A, B], [0, 0]] T). Tustin (Apollo's): Ad = (I - T/2 A)^-1 (I + T/2 A), Bd = B T.
[[nodiscard]] DiscreteModel discretize(const core::ErrorModel& m, double period_s, config::Discretization d);

struct DareSolution {
  core::Mat4 p;
  core::Gain k;  // u = -K e
  int iterations = 0;
  double residual = 0.0;  // max |P - riccati(P)| / max |P|
};

// Solves P = Q + Ad'P Ad - Ad'P Bd (R + Bd'P Bd)^-1 Bd'P Ad to full precision, then checks P symmetric positive
// definite and every eigenvalue of Ad - Bd K strictly inside the unit circle. Throws LqrError otherwise.
[[nodiscard]] DareSolution solve_dare(const DiscreteModel& dm, const std::array<double, 4>& q, double r);

// K = (R + Bd'P Bd)^-1 Bd'P Ad for a given P (also used by the Apollo-style comparison solver).
[[nodiscard]] core::Gain lqr_gain(const DiscreteModel& dm, const core::Mat4& p, double r) noexcept;

// One Riccati recursion step Q + Ad'P Ad - Ad'P Bd (R + Bd'P Bd)^-1 Bd'P Ad (symmetrised).
[[nodiscard]] core::Mat4 riccati_step(const DiscreteModel& dm, const core::Mat4& p, const std::array<double, 4>& q,
                                      double r) noexcept;

// The checks solve_dare applies to its answer: finite, P symmetric positive definite, every eigenvalue of
// Ad - Bd K strictly inside the unit circle. Throws LqrError naming the failed check.
void check_solution(const DiscreteModel& dm, const DareSolution& sol);

// The grid speeds of [lqr]: speed_min_mps + i * speed_step_mps up to speed_max_mps, with speed_max_mps always the
// last entry (a shorter last interval when the step does not divide the range). Throws LqrError when the grid
// would exceed core::kGainTableCapacity.
[[nodiscard]] std::vector<double> grid_speeds(const config::LqrSettings& s);

// Exact gain at one speed (discretise + solve); throws LqrError naming the speed.
[[nodiscard]] DareSolution solve_at_speed(const core::VehicleParams& v, const config::LqrSettings& s, double speed_mps);

struct GainGrid {
  std::vector<double> speeds_mps;
  std::vector<core::GainRow> gains;
  core::GainTableIdentity identity{};  // the input hash of (vehicle, [lqr]) and [lqr] period_s
  int worst_iterations = 0;
  double solve_seconds = 0.0;
};

// Solves every grid speed of [lqr]; throws LqrError naming the first speed that fails.
[[nodiscard]] GainGrid generate_gain_grid(const core::VehicleParams& v, const config::LqrSettings& s);

// Convenience for tools and tests: a firmware GainTable filled from the generated grid, identity included.
void fill_table(const GainGrid& grid, core::GainTable& table);

}  // namespace latctl::lqr
