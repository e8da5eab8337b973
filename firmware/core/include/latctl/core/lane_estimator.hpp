// A Kalman filter over the lane centre and the car's lateral motion (docs/controller.md, "The estimator"). It takes
// the place of dead reckoning plus the fixed-gain lane filter: the centre line in the vehicle frame, the body's
// lateral velocity, the yaw rate, the gyro's bias and the steering-angle sensor's offset, predicted every cycle
// from the single-track model the gains are solved on (the measured steering-wheel angle is its input), corrected
// by the gyro every cycle and by each camera frame at the cycle it was exposed in (the filter steps back to that
// cycle, corrects, and steps forward again over the inputs it kept). Fixed size, no heap, no I/O, bounded time.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

#include "latctl/core/lane_polynomial.hpp"
#include "latctl/core/vehicle.hpp"

namespace latctl::core {

inline constexpr int kEstStates = 8;
using EstVec = Eigen::Matrix<double, kEstStates, 1>;
using EstMat = Eigen::Matrix<double, kEstStates, kEstStates>;
using LaneMeas = Eigen::Matrix<double, 4, 1>;

// The state's components, in order.
namespace est {
inline constexpr int kC0 = 0;         // centre line at the vehicle, y = c0 + c1 x + c2 x^2 + c3 x^3 [m]
inline constexpr int kC1 = 1;         // its slope [rad]
inline constexpr int kC2 = 2;         // half its curvature [1/m]
inline constexpr int kC3 = 3;         // a sixth of its curvature rate [1/m^2]
inline constexpr int kVy = 4;         // lateral velocity of the body, left positive [m/s]
inline constexpr int kYawRate = 5;    // yaw rate [rad/s]
inline constexpr int kGyroBias = 6;   // the gyro reads yaw rate + this [rad/s]
inline constexpr int kSwaOffset = 7;  // the angle sensor reads the steering-wheel angle + this [rad]; a steady side
                                      // force, which has no state of its own, shows partly here and partly in vy
}  // namespace est

// The noise model, in SI units; the defaults are [controller]'s (controller.def). Sensor noise is per sample (the 100
// Hz gyro and angle sensor, one camera frame); the process terms are spectral densities of random walks (units per
// square root of a second).
struct EstimatorNoise {
  double gyro_noise_rad_s = 1.5e-3;                             // gyro white noise, rms per sample
  double gyro_bias_rad_s = 0.01;                                // rms of the gyro bias at start
  double gyro_bias_drift_rad_s = 1e-4;                          // per sqrt(s)
  double swa_noise_rad = 0.1 * 3.14159265358979323846 / 180.0;  // angle sensor noise, rms per sample
  double swa_offset_rad = 3.14159265358979323846 / 180.0;       // rms of its offset at start
  double swa_offset_drift_rad = 1e-3;                           // per sqrt(s)
  double lateral_accel_noise_mps2 = 0.3;                        // model error of the lateral equation, per sqrt(Hz)
  double yaw_accel_noise_rad_s2 = 0.1;                          // model error of the yaw equation, per sqrt(Hz)
  double lane_offset_noise_m = 0.01;          // c0 random walk per sqrt(s): what the line model leaves out
  double lane_heading_noise_rad = 0.002;      // c1 random walk per sqrt(s)
  double curvature_noise_per_m = 1e-3;        // c2 random walk per sqrt(s): curvature changing between clothoids
  double curvature_rate_noise_per_m2 = 2e-5;  // c3 random walk per sqrt(s)
  std::array<double, 4> camera = {0.02, 1e-3, 2e-5, 2e-7};  // one line's c0..c3 noise, rms per frame
  double lane_width_m = 0.05;  // rms error of the remembered width (a centre from one line)
};

// The continuous-time model at speed vx: dx/dt = a x + b swa_meas + w, E[w w'] = q dt (q: the random walks'
// densities on the diagonal). Below kMinModelSpeed_mps the single-track equations mean nothing (their 1/vx terms
// blow up); there the lateral velocity decays with kSlowDecay_s and the yaw rate follows the gyro alone.
struct EstimatorModel {
  EstMat a = EstMat::Zero();
  EstVec b = EstVec::Zero();
  EstMat q = EstMat::Zero();
};
inline constexpr double kMinModelSpeed_mps = 2.0;
inline constexpr double kSlowDecay_s = 0.1;
[[nodiscard]] EstimatorModel estimator_model(const VehicleParams& v, const EstimatorNoise& n, double vx_mps) noexcept;

// Zero-order-hold discretisation of a model over dt: phi = exp(a dt), gamma = int_0^dt exp(a t) dt b, both from one
// exponential of the augmented matrix [a b; 0 0] dt (Eigen's MatrixFunctions: Pade, scaling and squaring).
struct Discrete {
  EstMat phi = EstMat::Identity();
  EstVec gamma = EstVec::Zero();
};
[[nodiscard]] Discrete discretise(const EstimatorModel& m, double dt_s) noexcept;
// The covariance a step adds: q dt (the random walks, q = estimator_model().q) plus gamma swa_noise^2 gamma' (the
// angle sensor's noise is the model's input noise).
[[nodiscard]] EstMat step_noise(const EstMat& q, const Discrete& d, const EstimatorNoise& n, double dt_s) noexcept;

struct EstimatorParams {
  EstimatorNoise noise;
  double reset_m = 0.5;  // |c0 innovation| beyond this: another line (or the first after a gap), start again
  // The camera's innovation normalised by its covariance (chi-square with 4 degrees of freedom for a consistent
  // filter) beyond this is counted as an outlier but still taken (a camera that jumps is the supervisor's matter).
  double nis_gate = 18.47;  // chi2(4) at 0.999
};

// One camera frame's centre line and how it was formed.
struct CentreMeasurement {
  LanePolynomial centre;
  double exposure_time_s = 0.0;
  bool both_lines = true;  // false: one line shifted by half the remembered width
};

class LaneEstimator {
 public:
  // 0.64 s at 100 Hz, as the odometry's pose history: covers camera latency plus the lane age limit.
  static constexpr std::size_t kHistory = 64;

  void configure(const VehicleParams& v, const EstimatorParams& p) noexcept;
  void reset() noexcept;

  // One cycle: predict over dt with the measured steering-wheel angle at speed vx, then correct with the gyro
  // (gyro_ok false: no gyro this cycle). The first call only starts the clock. Records the cycle in the history.
  void predict(double time_s, double dt_s, double vx_mps, double swa_meas_rad, bool gyro_ok,
               double gyro_rad_s) noexcept;

  // A camera frame exposed at m.exposure_time_s: the filter steps back to the recorded cycle at or just before that
  // time, corrects there and steps forward again to now. The first frame initialises the lane states. False (and
  // nothing changed) when the frame is older than the history, newer than now, or non-finite.
  bool correct(const CentreMeasurement& m) noexcept;

  // Forget the lane (kept: the motion states and the sensor errors): the next frame starts it again.
  void drop_lane() noexcept { lane_valid_ = false; }

  [[nodiscard]] bool initialised() const noexcept { return lane_valid_; }
  [[nodiscard]] const EstVec& state() const noexcept { return x_; }
  [[nodiscard]] const EstMat& covariance() const noexcept { return p_; }
  [[nodiscard]] LanePolynomial centre() const noexcept { return {x_(0), x_(1), x_(2), x_(3)}; }

  // The last frame's normalised innovation squared (chi-square, 4 degrees of freedom) and counts.
  [[nodiscard]] double last_nis() const noexcept { return last_nis_; }
  [[nodiscard]] std::uint32_t frames() const noexcept { return frames_; }
  [[nodiscard]] std::uint32_t resets() const noexcept { return resets_; }
  [[nodiscard]] std::uint32_t outliers() const noexcept { return outliers_; }
  [[nodiscard]] bool last_frame_reset() const noexcept { return last_reset_; }
  // The last frame went through the update (not a start or restart of the lane): last_nis() is its NIS.
  [[nodiscard]] bool last_frame_corrected() const noexcept { return last_corrected_; }
  // Predictions that came out non-finite (the filter then started over).
  [[nodiscard]] std::uint32_t non_finite() const noexcept { return non_finite_; }

 private:
  struct Record {
    double t_s = 0.0;
    Discrete d;       // the step INTO this cycle
    double u = 0.0;   // the angle measured for it
    double vx = 0.0;  // its speed and step (rounded_step of dt: step_noise)
    double dt = 0.0;
    bool gyro_ok = false;
    double gyro = 0.0;
    EstVec x = EstVec::Zero();  // posterior of this cycle (after its gyro and any camera correction)
    EstMat p = EstMat::Zero();
  };

  void start_over() noexcept;  // the state and history of reset(), keeping the clock and the counters
  void gyro_update(EstVec& x, EstMat& p, double z) const noexcept;
  void step(const Record& r, EstVec& x, EstMat& p) const noexcept;
  [[nodiscard]] const Discrete& discrete_for(double vx, double dt) noexcept;
  [[nodiscard]] Record& at(std::size_t back) noexcept { return history_[(head_ + kHistory - back) % kHistory]; }

  VehicleParams vehicle_{};
  EstimatorParams params_{};
  EstMat q_ = EstMat::Zero();  // the random walks' densities (estimator_model().q, the same at every speed)

  bool have_time_ = false;
  bool lane_valid_ = false;
  EstVec x_ = EstVec::Zero();
  EstMat p_ = EstMat::Zero();
  std::array<Record, kHistory> history_{};
  std::size_t head_ = 0;
  std::size_t count_ = 0;

  // The discretisations of the last kStepCache (speed cell, rounded dt) pairs met, replaced oldest first: speed
  // noise of a few hundredths of a m/s moves between four or five cells, which then stay computed.
  struct CachedStep {
    double cell = 0.0;  // speed / kSpeedQuantum_mps, rounded
    double dt = -1.0;   // the rounded step; negative: an empty slot
    bool slow = false;  // below kMinModelSpeed_mps
    Discrete d;
  };
  static constexpr std::size_t kStepCache = 8;
  std::array<CachedStep, kStepCache> step_cache_{};
  std::size_t step_cache_next_ = 0;

  double last_nis_ = 0.0;
  std::uint32_t frames_ = 0;
  std::uint32_t resets_ = 0;
  std::uint32_t outliers_ = 0;
  std::uint32_t non_finite_ = 0;
  bool last_reset_ = false;
  bool last_corrected_ = false;
};

}  // namespace latctl::core
