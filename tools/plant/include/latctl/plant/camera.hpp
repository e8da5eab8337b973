// The lane camera: samples each true lane line ahead of the vehicle, expresses it in the vehicle frame, fits a cubic
// by least squares over [0, view range], adds noise to c0/c1 and applies the scenario's quality overrides.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "latctl/plant/messages.hpp"
#include "latctl/plant/noise.hpp"
#include "latctl/plant/road.hpp"

namespace latctl::plant {

struct CameraParams {
  double rate_hz = 20.0;
  double latency_s = 0.06;
  double view_range_m = 60.0;
  double c0_noise_std_m = 0.02;
  double c1_noise_std_rad = 0.001;
  double c2_noise_std_per_m = 0.0;  // a real camera's curvature noise (0: c2, c3 exactly as fitted)
  double c3_noise_std_per_m2 = 0.0;
  double sample_spacing_m = 1.0;  // along the road, between the points the fit sees
};

// Least-squares y = c0 + c1 x + c2 x^2 + c3 x^3 (returned as {c0, c1, c2, c3}). x is scaled by x_scale_m inside so
// that the normal matrix stays well conditioned at 60 m. Needs >= 4 distinct x; returns false otherwise.
[[nodiscard]] bool fit_cubic(std::span<const double> x, std::span<const double> y, double x_scale_m,
                             std::array<double, 4>* coeffs);

class Camera {
 public:
  Camera(const CameraParams& params, std::uint64_t seed);

  // Noise-free measurement of one line seen from `vehicle` (CG pose), whose foot point on the road is s_vehicle_m.
  // Quality 3 when at least 8 points over >= 5 m were seen, else 0 (line absent: zero coefficients and range).
  [[nodiscard]] LaneLineMeasurement measure(const Road& road, const Pose2& vehicle, double s_vehicle_m,
                                            LaneSide side) const;

  // A full frame exposed at exposure_time_s: both lines, noise on c0..c3, quality overrides (-1 = no override;
  // 0 = dropped out: the line is reported absent). Noise is drawn for both lines every frame, dropped or not, so
  // a dropout does not shift the noise of later frames; c2, c3 noise is drawn after c0, c1's (and only when its
  // standard deviation is not 0), so a camera without it sees exactly the c0, c1 noise it saw before.
  [[nodiscard]] CameraFrame capture(double exposure_time_s, const Road& road, const Pose2& vehicle, double s_vehicle_m,
                                    int left_quality_override, int right_quality_override);

  [[nodiscard]] const CameraParams& params() const noexcept { return params_; }

 private:
  CameraParams params_;
  Noise noise_;
};

}  // namespace latctl::plant
