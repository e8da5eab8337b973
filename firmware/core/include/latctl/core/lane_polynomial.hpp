// A lane line or centre line as the cubic y = c0 + c1 x + c2 x^2 + c3 x^3 in the vehicle frame, with its
// geometry (heading, the robust curvature of docs/theory.md, section 7, curvature rate along the arc).
#pragma once

namespace latctl::core {

struct LanePolynomial {
  double c0 = 0.0;  // m
  double c1 = 0.0;  // slope (rad for small angles)
  double c2 = 0.0;  // 1/m
  double c3 = 0.0;  // 1/m^2

  [[nodiscard]] constexpr double y(double x) const noexcept { return c0 + x * (c1 + x * (c2 + x * c3)); }
  [[nodiscard]] constexpr double dy(double x) const noexcept { return c1 + x * (2.0 * c2 + 3.0 * c3 * x); }
  [[nodiscard]] constexpr double d2y(double x) const noexcept { return 2.0 * c2 + 6.0 * c3 * x; }
  [[nodiscard]] constexpr double d3y() const noexcept { return 6.0 * c3; }

  // Tangent direction relative to the x axis, atan(dy/dx), in (-pi/2, pi/2).
  [[nodiscard]] double heading(double x) const noexcept;

  // kappa = y'' / (1 + y'^2)^(3/2): finite for every finite polynomial, 0 on a straight road. (Never 1/(2 c2):
  // that divides by zero on a straight road.) Positive = curving left.
  [[nodiscard]] double curvature(double x) const noexcept;

  // d kappa / d s (arc length), the geometric invariant that carries c3 through a change of frame.
  [[nodiscard]] double curvature_rate(double x) const noexcept;

  [[nodiscard]] bool finite() const noexcept;
};

// The mean of two polynomials, coefficient by coefficient (the centre of the left and right line).
[[nodiscard]] constexpr LanePolynomial mean(const LanePolynomial& a, const LanePolynomial& b) noexcept {
  return {0.5 * (a.c0 + b.c0), 0.5 * (a.c1 + b.c1), 0.5 * (a.c2 + b.c2), 0.5 * (a.c3 + b.c3)};
}

}  // namespace latctl::core
