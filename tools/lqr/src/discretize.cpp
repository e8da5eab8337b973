// Continuous error model -> discrete model at the loop period: exact zero-order hold or Apollo's Tustin form.
#include <cmath>
#include <string>

#include <Eigen/LU>
#include <unsupported/Eigen/MatrixFunctions>

#include "latctl/lqr/lqr.hpp"

namespace latctl::lqr {

namespace {

using Mat5 = Eigen::Matrix<double, 5, 5>;

// exp([[A, B], [0, 0]] T) = [[Ad, Bd], [0, 1]]: the exact ZOH of state and input together, no A^-1 needed
// (A is singular: e_d and e_phi are pure integrators).
DiscreteModel zoh(const core::ErrorModel& m, double t) {
  Mat5 aug = Mat5::Zero();
  aug.topLeftCorner<4, 4>() = m.a * t;
  aug.topRightCorner<4, 1>() = m.b1 * t;
  const Mat5 e = aug.exp();
  return {e.topLeftCorner<4, 4>(), e.topRightCorner<4, 1>()};
}

// Apollo's bilinear form. Bd = B T is Apollo's choice, not the exact bilinear input matrix; kept as Apollo has it
// because this discretisation exists to compare against Apollo.
DiscreteModel tustin(const core::ErrorModel& m, double t) {
  const core::Mat4 i = core::Mat4::Identity();
  const core::Mat4 lhs = i - 0.5 * t * m.a;
  const core::Mat4 rhs = i + 0.5 * t * m.a;
  return {lhs.partialPivLu().solve(rhs), m.b1 * t};
}

}  // namespace

DiscreteModel discretize(const core::ErrorModel& m, double period_s, config::Discretization d) {
  if (!(std::isfinite(period_s) && period_s > 0.0)) {
    throw LqrError("discretize: period_s must be finite and > 0, got " + std::to_string(period_s));
  }
  DiscreteModel dm = d == config::Discretization::kZoh ? zoh(m, period_s) : tustin(m, period_s);
  if (!dm.ad.allFinite() || !dm.bd.allFinite()) throw LqrError("discretize: non-finite discrete model");
  return dm;
}

}  // namespace latctl::lqr
