// Centre line and remembered lane width.
#include "latctl/core/centre_line.hpp"

namespace latctl::core {

CentreLineEstimator::CentreLineEstimator(double default_width_m, double min_width_m, double max_width_m) noexcept
    : default_width_m_(default_width_m),
      min_width_m_(min_width_m),
      max_width_m_(max_width_m),
      width_m_(default_width_m) {}

CentreLine CentreLineEstimator::update(const LanePolynomial* left, const LanePolynomial* right) noexcept {
  CentreLine out;
  if (left && right) {
    // Width at the vehicle (x = 0), the same quantity the one-line shift below uses, so that losing a line does not
    // move the centre at x = 0.
    const double width = left->c0 - right->c0;
    if (!(width >= min_width_m_ && width <= max_width_m_)) {
      out.inconsistent = true;  // crossed or absurdly spaced lines: neither can be trusted
      return out;
    }
    width_m_ = width;
    out.source = CentreSource::kBoth;
    out.poly = mean(*left, *right);
    return out;
  }
  if (left) {
    out.source = CentreSource::kLeftOnly;
    out.poly = *left;
    out.poly.c0 -= 0.5 * width_m_;
    return out;
  }
  if (right) {
    out.source = CentreSource::kRightOnly;
    out.poly = *right;
    out.poly.c0 += 0.5 * width_m_;
    return out;
  }
  return out;
}

}  // namespace latctl::core
