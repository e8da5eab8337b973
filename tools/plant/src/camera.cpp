// Lane-line sampling and the least-squares cubic fit of the camera model.
#include "latctl/plant/camera.hpp"

#include <cmath>
#include <vector>

#include <Eigen/Dense>

namespace latctl::plant {
namespace {

constexpr int kNominalQuality = 3;
constexpr std::size_t kMinPoints = 8;
constexpr double kMinRange_m = 5.0;

void apply_quality(LaneLineMeasurement* m, int override_quality) {
  if (override_quality < 0 || m->quality == 0) return;
  m->quality = override_quality;
  if (override_quality == 0) *m = LaneLineMeasurement{};
}

}  // namespace

bool fit_cubic(std::span<const double> x, std::span<const double> y, double x_scale_m, std::array<double, 4>* coeffs) {
  if (x.size() != y.size() || x.size() < 4 || !(x_scale_m > 0.0)) return false;
  const auto n = static_cast<Eigen::Index>(x.size());
  Eigen::MatrixX4d a(n, 4);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double u = x[static_cast<std::size_t>(i)] / x_scale_m;
    a(i, 0) = 1.0;
    a(i, 1) = u;
    a(i, 2) = u * u;
    a(i, 3) = u * u * u;
    b(i) = y[static_cast<std::size_t>(i)];
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixX4d> qr(a);
  if (qr.rank() < 4) return false;
  const Eigen::Vector4d p = qr.solve(b);
  double scale = 1.0;
  for (int k = 0; k < 4; ++k) {
    (*coeffs)[static_cast<std::size_t>(k)] = p(k) / scale;
    scale *= x_scale_m;
  }
  return true;
}

Camera::Camera(const CameraParams& params, std::uint64_t seed) : params_(params), noise_(seed, NoiseStream::kCamera) {}

LaneLineMeasurement Camera::measure(const Road& road, const Pose2& vehicle, double s_vehicle_m, LaneSide side) const {
  const double c = std::cos(vehicle.heading_rad);
  const double sn = std::sin(vehicle.heading_rad);
  std::vector<double> xs;
  std::vector<double> ys;
  // Start a little behind the foot point (the line point abeam can sit behind it when the car is yawed) and stop
  // where the markings end: the camera sees nothing beyond the road's last metre.
  const double s_begin = s_vehicle_m - 10.0;
  const double s_end = std::min(road.length_m(), s_vehicle_m + 1.5 * params_.view_range_m + 10.0);
  double last_x = -1e300;
  for (double s = s_begin; s <= s_end; s += params_.sample_spacing_m) {
    const RoadPoint p = road.lane_line(s, side);
    const double dx = p.x_m - vehicle.x_m;
    const double dy = p.y_m - vehicle.y_m;
    const double xv = c * dx + sn * dy;
    const double yv = -sn * dx + c * dy;
    if (xv > params_.view_range_m) break;
    if (xv < 0.0 || xv <= last_x) continue;  // behind the car, or the line folds back in view: not a function y(x)
    xs.push_back(xv);
    ys.push_back(yv);
    last_x = xv;
  }
  LaneLineMeasurement m;
  if (xs.size() < kMinPoints || xs.back() < kMinRange_m) return m;
  std::array<double, 4> k{};
  if (!fit_cubic(xs, ys, xs.back(), &k)) return m;
  m.c0_m = k[0];
  m.c1_rad = k[1];
  m.c2_per_m = k[2];
  m.c3_per_m2 = k[3];
  m.quality = kNominalQuality;
  m.view_range_m = xs.back();
  return m;
}

CameraFrame Camera::capture(double exposure_time_s, const Road& road, const Pose2& vehicle, double s_vehicle_m,
                            int left_quality_override, int right_quality_override) {
  CameraFrame f;
  f.exposure_time_s = exposure_time_s;
  f.publish_time_s = exposure_time_s + params_.latency_s;
  f.left = measure(road, vehicle, s_vehicle_m, LaneSide::kLeft);
  f.right = measure(road, vehicle, s_vehicle_m, LaneSide::kRight);
  const double n_left_c0 = noise_.gaussian(0.0, params_.c0_noise_std_m);
  const double n_left_c1 = noise_.gaussian(0.0, params_.c1_noise_std_rad);
  const double n_right_c0 = noise_.gaussian(0.0, params_.c0_noise_std_m);
  const double n_right_c1 = noise_.gaussian(0.0, params_.c1_noise_std_rad);
  const double n_left_c2 = noise_.gaussian(0.0, params_.c2_noise_std_per_m);
  const double n_left_c3 = noise_.gaussian(0.0, params_.c3_noise_std_per_m2);
  const double n_right_c2 = noise_.gaussian(0.0, params_.c2_noise_std_per_m);
  const double n_right_c3 = noise_.gaussian(0.0, params_.c3_noise_std_per_m2);
  if (f.left.quality > 0) {
    f.left.c0_m += n_left_c0;
    f.left.c1_rad += n_left_c1;
    f.left.c2_per_m += n_left_c2;
    f.left.c3_per_m2 += n_left_c3;
  }
  if (f.right.quality > 0) {
    f.right.c0_m += n_right_c0;
    f.right.c1_rad += n_right_c1;
    f.right.c2_per_m += n_right_c2;
    f.right.c3_per_m2 += n_right_c3;
  }
  apply_quality(&f.left, left_quality_override);
  apply_quality(&f.right, right_quality_override);
  return f;
}

}  // namespace latctl::plant
