// The discrete algebraic Riccati equation solved to full precision by the structured doubling algorithm, then
// checked (symmetry, positive definiteness, residual, closed-loop stability) before a gain is handed out.
#include <cmath>
#include <complex>
#include <cstdio>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "latctl/lqr/lqr.hpp"

namespace latctl::lqr {

namespace {

using core::Mat4;

std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

double max_abs(const Mat4& m) { return m.cwiseAbs().maxCoeff(); }

// Doubling converges quadratically, so 1e-13 relative change means the next step would change P by ~1e-26:
// P is then as exact as double rounding allows. The cap only guards against a pencil with unit-circle
// eigenvalues (not stabilisable/detectable), where doubling stalls instead of converging.
constexpr double kRelChangeTol = 1e-13;
constexpr int kMaxDoublings = 100;
// A converged P satisfies the Riccati equation to rounding (~1e-15 relative here); 1e-10 leaves room for
// ill-conditioning while still rejecting a wrong answer.
constexpr double kResidualTol = 1e-10;
constexpr double kSymmetryTol = 1e-10;

Mat4 q_matrix(const std::array<double, 4>& q) {
  Mat4 m = Mat4::Zero();
  for (int i = 0; i < 4; ++i) m(i, i) = q[static_cast<std::size_t>(i)];
  return m;
}

}  // namespace

core::Gain lqr_gain(const DiscreteModel& dm, const core::Mat4& p, double r) noexcept {
  const core::Vec4 pb = p * dm.bd;
  const double s = r + dm.bd.dot(pb);   // R + Bd'P Bd (scalar: one input)
  return (pb.transpose() * dm.ad) / s;  // (R + Bd'P Bd)^-1 Bd'P Ad, using P = P'
}

core::Mat4 riccati_step(const DiscreteModel& dm, const core::Mat4& p, const std::array<double, 4>& q,
                        double r) noexcept {
  const core::Vec4 pb = p * dm.bd;
  const double s = r + dm.bd.dot(pb);
  const Eigen::Matrix<double, 1, 4> bpa = pb.transpose() * dm.ad;
  Mat4 next = q_matrix(q) + dm.ad.transpose() * p * dm.ad - bpa.transpose() * bpa / s;
  return 0.5 * (next + next.transpose());
}

DareSolution solve_dare(const DiscreteModel& dm, const std::array<double, 4>& q, double r) {
  for (double qi : q) {
    if (!(std::isfinite(qi) && qi > 0.0)) throw LqrError("DARE: every q must be finite and > 0, got " + fmt(qi));
  }
  if (!(std::isfinite(r) && r > 0.0)) throw LqrError("DARE: r must be finite and > 0, got " + fmt(r));
  if (!dm.ad.allFinite() || !dm.bd.allFinite()) throw LqrError("DARE: non-finite Ad or Bd");

  // Structured doubling (Chu, Fan, Lin 2005): A0 = Ad, G0 = Bd R^-1 Bd', H0 = Q;
  // W = I + G H; A <- A W^-1 A; G <- G + A W^-1 G A'; H <- H + A' H W^-1 A. H -> P.
  Mat4 a = dm.ad;
  Mat4 g = dm.bd * dm.bd.transpose() / r;
  Mat4 h = q_matrix(q);
  const Mat4 eye = Mat4::Identity();
  DareSolution sol;
  bool converged = false;
  double change = 0.0;
  for (int k = 1; k <= kMaxDoublings; ++k) {
    const Eigen::PartialPivLU<Mat4> w(eye + g * h);
    const Mat4 wa = w.solve(a);
    const Mat4 wg = w.solve(g);
    Mat4 h_next = h + a.transpose() * h * wa;
    Mat4 g_next = g + a * wg * a.transpose();
    a = a * wa;
    h_next = 0.5 * (h_next + h_next.transpose());
    g = 0.5 * (g_next + g_next.transpose());
    if (!h_next.allFinite() || !a.allFinite() || !g.allFinite()) {
      throw LqrError("DARE: doubling produced non-finite values at iteration " + std::to_string(k));
    }
    change = max_abs(h_next - h) / max_abs(h_next);
    h = h_next;
    sol.iterations = k;
    if (change <= kRelChangeTol) {
      converged = true;
      break;
    }
  }
  if (!converged) {
    throw LqrError("DARE: not converged after " + std::to_string(kMaxDoublings) + " doublings (relative change " +
                   fmt(change) + ")");
  }

  sol.p = h;
  sol.k = lqr_gain(dm, sol.p, r);
  sol.residual = max_abs(sol.p - riccati_step(dm, sol.p, q, r)) / max_abs(sol.p);
  check_solution(dm, sol);
  if (!(sol.residual <= kResidualTol)) {
    throw LqrError("DARE: residual " + fmt(sol.residual) + " exceeds " + fmt(kResidualTol));
  }
  return sol;
}

void check_solution(const DiscreteModel& dm, const DareSolution& sol) {
  if (!sol.p.allFinite() || !sol.k.allFinite()) throw LqrError("DARE: non-finite P or K");
  const double asym = max_abs(sol.p - sol.p.transpose()) / max_abs(sol.p);
  if (!(asym <= kSymmetryTol)) throw LqrError("DARE: P is not symmetric (relative asymmetry " + fmt(asym) + ")");
  const Eigen::LLT<Mat4> llt(sol.p);
  if (llt.info() != Eigen::Success) throw LqrError("DARE: P is not positive definite");
  const Mat4 closed = dm.ad - dm.bd * sol.k;
  const Eigen::EigenSolver<Mat4> es(closed, false);
  if (es.info() != Eigen::Success) throw LqrError("DARE: closed-loop eigenvalues did not converge");
  for (int i = 0; i < 4; ++i) {
    const double mag = std::abs(es.eigenvalues()(i));
    if (!(mag < 1.0)) {
      throw LqrError("DARE: closed-loop eigenvalue with |lambda| = " + fmt(mag) + " is not inside the unit circle");
    }
  }
}

}  // namespace latctl::lqr
