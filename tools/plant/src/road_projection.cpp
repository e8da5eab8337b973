// Projection of world points onto the road centre line: a scan to find the right basin, then a safeguarded Newton
// iteration on the orthogonality condition (p - r(s)) . t(s) = 0.
#include <algorithm>
#include <cmath>

#include "latctl/plant/road.hpp"

namespace latctl::plant {
namespace {

// Sampling step of the scan. Consecutive samples of a road with radius >= ~2 m then never skip a distance basin.
constexpr double kScanStep_m = 0.5;
// How far the search may wander along the straight extensions before it gives up moving the window.
constexpr double kMaxExtension_m = 1.0e5;

}  // namespace

double Road::distance2(double x_m, double y_m, double s_m) const noexcept {
  const RoadPoint r = at(s_m);
  const double dx = x_m - r.x_m;
  const double dy = y_m - r.y_m;
  return dx * dx + dy * dy;
}

Projection Road::refine(double x_m, double y_m, double s_lo, double s_hi, double s0) const {
  // g(s) = (p - r) . t is > 0 before the foot point and < 0 after it; g'(s) = -(1 - k e).
  auto g = [&](double s, double* slope, RoadPoint* rp) {
    *rp = at(s);
    const double c = std::cos(rp->heading_rad);
    const double sn = std::sin(rp->heading_rad);
    const double dx = x_m - rp->x_m;
    const double dy = y_m - rp->y_m;
    const double e = -dx * sn + dy * c;
    *slope = -(1.0 - rp->curvature_per_m * e);
    return dx * c + dy * sn;
  };
  double lo = s_lo;
  double hi = s_hi;
  double s = std::clamp(s0, lo, hi);
  RoadPoint rp;
  double slope = 0.0;
  for (int it = 0; it < 100; ++it) {
    const double gs = g(s, &slope, &rp);
    if (gs == 0.0) break;
    if (gs > 0.0) {
      lo = s;
    } else {
      hi = s;
    }
    const double tol = 1e-12 * std::max(1.0, std::abs(s));
    const double newton = slope < -1e-3 ? s - gs / slope : std::nan("");
    if (std::abs(newton - s) <= tol) {  // converged (false for NaN)
      s = newton;
      break;
    }
    const double next = (newton > lo && newton < hi) ? newton : 0.5 * (lo + hi);  // outside the bracket: bisect
    if (hi - lo <= tol) {
      s = next;
      break;
    }
    s = next;
  }
  rp = at(s);
  Projection p;
  p.s_m = s;
  p.heading_rad = rp.heading_rad;
  p.curvature_per_m = rp.curvature_per_m;
  p.lateral_m = -(x_m - rp.x_m) * std::sin(rp.heading_rad) + (y_m - rp.y_m) * std::cos(rp.heading_rad);
  return p;
}

Projection Road::project_near(double x_m, double y_m, double s_hint_m, double window_m) const {
  if (!(std::isfinite(x_m) && std::isfinite(y_m) && std::isfinite(s_hint_m) && std::isfinite(window_m))) {
    const double nan = std::nan("");
    return Projection{nan, nan, nan, nan};
  }
  const double half = std::max(window_m, 2.0 * kScanStep_m);
  // Fast path for tracking: plain Newton from the hint. Accepted only if it converges inside the window onto a
  // distance minimum (1 - k e > 0.1: well away from the centre of curvature), i.e. in the basin the hint names.
  {
    double s = s_hint_m;
    for (int it = 0; it < 8; ++it) {
      const RoadPoint rp = at(s);
      const double c = std::cos(rp.heading_rad);
      const double sn = std::sin(rp.heading_rad);
      const double dx = x_m - rp.x_m;
      const double dy = y_m - rp.y_m;
      const double e = -dx * sn + dy * c;
      const double stiffness = 1.0 - rp.curvature_per_m * e;
      if (!(stiffness > 0.1)) break;
      const double next = s + (dx * c + dy * sn) / stiffness;
      if (!(std::abs(next - s_hint_m) < half)) break;
      if (std::abs(next - s) < 1e-10) return refine(x_m, y_m, next - kScanStep_m, next + kScanStep_m, next);
      s = next;
    }
  }
  double lo = s_hint_m - half;
  double hi = s_hint_m + half;
  for (;;) {
    const auto n = static_cast<int>(std::ceil((hi - lo) / kScanStep_m));
    const double step = (hi - lo) / n;
    int best = 0;
    double best_d2 = distance2(x_m, y_m, lo);
    for (int i = 1; i <= n; ++i) {
      const double d2 = distance2(x_m, y_m, lo + i * step);
      if (d2 < best_d2) {
        best_d2 = d2;
        best = i;
      }
    }
    // Minimum on the window's edge: the foot point lies further along; slide the window that way.
    const bool at_low_edge = best == 0 && lo > -kMaxExtension_m;
    const bool at_high_edge = best == n && hi < length_m_ + kMaxExtension_m;
    if (at_low_edge || at_high_edge) {
      const double shift = at_low_edge ? -half : half;
      lo += shift;
      hi += shift;
      continue;
    }
    const double s_best = lo + best * step;
    return refine(x_m, y_m, std::max(lo, s_best - step), std::min(hi, s_best + step), s_best);
  }
}

Projection Road::project_global(double x_m, double y_m) const {
  if (!(std::isfinite(x_m) && std::isfinite(y_m))) return project_near(x_m, y_m, 0.0);
  const auto n = static_cast<int>(std::ceil(length_m_ / kScanStep_m));
  const double step = length_m_ / n;
  double best_s = 0.0;
  double best_d2 = distance2(x_m, y_m, 0.0);
  for (int i = 1; i <= n; ++i) {
    const double s = i * step;
    const double d2 = distance2(x_m, y_m, s);
    if (d2 < best_d2) {
      best_d2 = d2;
      best_s = s;
    }
  }
  // The local search from the best sample also handles points whose foot lies on an end extension.
  return project_near(x_m, y_m, best_s, 2.0 * step);
}

}  // namespace latctl::plant
