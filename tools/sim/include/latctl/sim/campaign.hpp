// The robustness campaign (`latctl sim --campaign N`): N cases, each one car that is not the configured one, one
// set of conditions and one road, and every controller on each through the same firmware pipeline. The controller
// is configured for the nominal vehicle file every time (the gains, the estimator, the limits: what would ship); only
// the plant changes. Each case draws, from the ranges of docs/sim.md ("The robustness campaign"): mass, yaw inertia,
// front and rear cornering stiffness, friction and tyre shape, EPS delay and bandwidth, camera rate, latency and
// noise, yaw-rate noise and bias, steering-angle offset, a steady crosswind and a road bank; and one road (a straight,
// a constant curve from R 100 m at 15 m/s to R 800 m at 33 m/s, a lane change, or one of the suite's tracking roads).
// Per controller and case it measures the steady offset, the peak error after the first 5 s, the rms rate of the
// steering-wheel command on a straight with only sensor noise (a second run of the same car), and limit violations.
// A case depends only on (seed, its index): the first 50 cases of a 200-case campaign are the 50 of a 50-case one.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "latctl/plant/scenario.hpp"
#include "latctl/sim/sim_run.hpp"

namespace latctl::sim {

// The ranges every case draws from (uniform unless said otherwise; docs/sim.md gives the reasons).
struct CampaignRanges {
  double mass_scale[2] = {0.8, 1.2};
  double yaw_inertia_scale[2] = {0.75, 1.25};
  double cornering_stiffness_scale[2] = {0.75, 1.25};  // front and rear drawn independently
  double friction[2] = {0.4, 1.0};
  double tyre_shape_c[2] = {1.2, 1.5};
  double tyre_curvature_e[2] = {-0.5, 0.5};
  double eps_delay_s[2] = {0.0, 0.06};
  double eps_bandwidth_hz[2] = {5.0, 12.0};
  double camera_rate_hz[2] = {10.0, 30.0};
  double camera_latency_s[2] = {0.04, 0.12};
  double camera_c0_noise_m[2] = {0.01, 0.04};
  double camera_c1_noise_rad[2] = {0.0005, 0.002};
  double camera_c2_noise_per_m[2] = {0.0, 5e-5};
  double camera_c3_noise_per_m2[2] = {0.0, 5e-7};
  double yaw_rate_noise_rad_s[2] = {0.0005, 0.002};
  double yaw_rate_bias_rad_s = 0.01;            // +-
  double swa_offset_deg = 1.0;                  // +- (the steering-wheel angle sensor's)
  double crosswind_speed_mps[2] = {0.0, 20.0};  // side force 0.5 rho (Cy A) w^2, either side
  double crosswind_cy_area_m2 = 3.0;            // side-force coefficient x side area of a mid-size saloon
  double crosswind_arm_m[2] = {0.0, 0.5};       // centre of pressure ahead of the CG
  double bank_percent = 4.0;                    // +-
  double straight_speed_mps[2] = {15.0, 33.0};  // the noise-only straight run, and the straight road
  double lane_change_speed_mps[2] = {15.0, 30.0};
  double lane_change_accel_mps2[2] = {1.0, 2.5};  // peak lateral acceleration of the lane change
};

[[nodiscard]] const CampaignRanges& campaign_ranges() noexcept;

// The suite's tracking roads the campaign draws from (stress and fault scenarios are not lane holding).
[[nodiscard]] const std::vector<std::string>& campaign_suite_roads();

struct CampaignCase {
  std::size_t index = 0;
  std::uint64_t seed = 0;               // the plant's noise seed
  std::string road;                     // "straight", "curve", "lane_change" or a suite scenario's name
  double speed_mps = 0.0;               // straight, curve, lane change (suite roads: their own profile; 0 here)
  double radius_m = 0.0;                // curve: signed radius (+ left)
  double lane_change_accel_mps2 = 0.0;  // lane change: signed peak lateral acceleration (+ to the left first)
  double mass_scale = 1.0;
  double yaw_inertia_scale = 1.0;
  double cf_scale = 1.0;
  double cr_scale = 1.0;
  double friction = 1.0;
  double tyre_shape_c = 1.3;
  double tyre_curvature_e = 0.0;
  double eps_delay_s = 0.02;
  double eps_bandwidth_hz = 10.0;
  double camera_rate_hz = 20.0;
  double camera_latency_s = 0.06;
  double camera_c0_noise_m = 0.02;
  double camera_c1_noise_rad = 0.001;
  double camera_c2_noise_per_m = 0.0;
  double camera_c3_noise_per_m2 = 0.0;
  double yaw_rate_noise_rad_s = 0.001;
  double yaw_rate_bias_rad_s = 0.0;
  double swa_offset_deg = 0.0;
  double crosswind_force_n = 0.0;
  double crosswind_arm_m = 0.0;
  double bank_percent = 0.0;
  double straight_speed_mps = 25.0;  // the noise-only straight run
};

// Cases 0 .. n-1 of the campaign with this seed.
[[nodiscard]] std::vector<CampaignCase> draw_campaign(std::size_t n, std::uint64_t seed);

// The case's car (the plant's): its understeer gradient Kv [rad/(m/s^2)] and, when it oversteers (Kv < 0), the
// critical speed sqrt(L / -Kv) above which its yaw motion is unstable without a driver; empty otherwise.
[[nodiscard]] double case_understeer_gradient(const core::VehicleParams& nominal, const CampaignCase& c) noexcept;
[[nodiscard]] std::optional<double> case_critical_speed_mps(const core::VehicleParams& nominal,
                                                            const CampaignCase& c) noexcept;

// What a constant road (a straight or a constant curve) asks of the case's car in steady state: the
// steering-wheel command that holds the road's curvature at its speed, from the plant's own tyres (the Pacejka
// curves inverted on their rising side), the case's side wind and bank, and the angle sensor's offset (the EPS follows
// the command less the offset); and the firmware's angle limit at that speed. No law can hold such a road within the
// limits when the command lies beyond the limit, or when an axle needs more than its peak force (beyond friction: no
// command at all). Suite roads and lane changes have no single steady state: `constant_road` false, the rest NaN.
struct SteadyDemand {
  bool constant_road = false;
  bool beyond_friction = false;
  double swa_cmd_deg = std::numeric_limits<double>::quiet_NaN();  // signed, + left
  double vy_mps = std::numeric_limits<double>::quiet_NaN();       // the body's lateral velocity there
  double angle_limit_deg = std::numeric_limits<double>::quiet_NaN();
  [[nodiscard]] bool beyond_limits() const noexcept {
    return constant_road && (beyond_friction || std::fabs(swa_cmd_deg) > angle_limit_deg);
  }
};
[[nodiscard]] SteadyDemand steady_demand(const SimSetup& nominal, const CampaignCase& c);

// What a case changes: the plant's car and its parameters, and the one configured number the integrator measures
// on the car (the camera's latency); everything else the controller gets is the nominal vehicle file's.
[[nodiscard]] SimSetup case_setup(const SimSetup& nominal, const CampaignCase& c, bool with_disturbances = true);
// The case's road as a scenario (a suite road is loaded from its file by the caller and passed in).
[[nodiscard]] plant::Scenario case_scenario(const CampaignCase& c, const plant::Scenario* suite_road);
// The noise-only straight: the case's car and sensors, no bias, crosswind or bank.
[[nodiscard]] plant::Scenario straight_noise_scenario(const CampaignCase& c);

inline constexpr double kCampaignTransient_s = 5.0;  // peak error and command rate are taken from here on

enum class CaseOutcome : std::uint8_t { kHeld, kNotSteering, kAtAngleLimit, kOversteer, kUndersteer };

struct CampaignMetrics {
  std::optional<double> steady_offset_m;     // |mean e| over the road's steady-state window (roads that have one)
  double peak_error_m = 0.0;                 // max |e| from kCampaignTransient_s on
  double straight_swa_rate_rms_deg_s = 0.0;  // rms d(command)/dt on the noise-only straight, from 5 s on
  std::uint64_t limit_violations = 0;        // both runs
  // Share of the road run's steering cycles from kCampaignTransient_s on with the command within
  // kAngleLimitBand_deg of the speed-dependent angle limit: a case above kAngleLimitedShare asks for more steering
  // than the ISO 11270 budget the configured vehicle's limit allows, and no law can hold the lane in it.
  double angle_limited_share = 0.0;
  // Share of the road run's cycles from kCampaignTransient_s on with the steering request set. Below
  // kAngleLimitedShare the controller mostly did not steer: most often because the car's steady angle on the curve
  // (measured wheel angle, offset included) lies beyond the angle limit, so the bumpless engage never happens.
  double steering_share = 0.0;
  // Shares of the steering cycles from kCampaignTransient_s on in which the rate limiter cut the command: the
  // firmware's limit_active bit set with the command short of the angle band (so not the angle limit). On the
  // noise-only straight nothing but sensor noise asks for steering, so every such cycle is noise the law let
  // through and the limiter, not the design, removed; on the road run the share is authority the loop lost.
  double straight_rate_limited_share = 0.0;
  double rate_limited_share = 0.0;
  // case_outcome() of these metrics and the case's car, set by run_campaign (campaign_metrics leaves kHeld).
  CaseOutcome outcome = CaseOutcome::kHeld;
};

inline constexpr double kAngleLimitBand_deg = 0.2;
inline constexpr double kAngleLimitedShare = 0.5;
inline constexpr double kPeakTarget_m = 0.12;  // lqr's bound on the p95 peak error after kCampaignTransient_s

// What happened in a case, for one controller: held (peak error after kCampaignTransient_s within kPeakTarget_m),
// or, beyond it, the first of these that applies: the controller steered less than kAngleLimitedShare of the time;
// the angle limit cut at least kLimitShapedShare of its steering cycles; the case's car oversteers (Kv < 0); it
// understeers (a transient the loop did not hold within the bound).
inline constexpr double kLimitShapedShare = 0.1;
[[nodiscard]] CaseOutcome case_outcome(const CampaignMetrics& m, double understeer_gradient) noexcept;
[[nodiscard]] const char* to_string(CaseOutcome o) noexcept;

// One case for one controller: the road run and the noise-only straight run (traces kept), as run_campaign runs them.
struct CampaignCaseRuns {
  RunResult road;
  RunResult straight;
  LimitModel limits;  // the road run's
};
[[nodiscard]] CampaignCaseRuns run_campaign_case(const SimSetup& nominal, const CampaignCase& c, ControllerKind k);

// From a road run and its straight run; `limits` is the road run's angle limit (limit_model_for).
[[nodiscard]] CampaignMetrics campaign_metrics(const RunResult& road, const RunResult& straight,
                                               const LimitModel& limits);
// rms of the controller's command rate over rows with t >= from_s (deg/s).
[[nodiscard]] double command_rate_rms_deg_s(const std::vector<TraceRow>& rows, double from_s);
// CampaignMetrics::rate_limited_share of one run's rows (from kCampaignTransient_s on).
[[nodiscard]] double rate_limited_share(const std::vector<TraceRow>& rows, const LimitModel& limits);

struct CampaignOptions {
  std::size_t cases = 200;
  std::uint64_t seed = 1;
  unsigned jobs = 2;
  std::vector<ControllerKind> controllers = all_controllers();
};

struct CampaignResult {
  std::uint64_t seed = 0;
  std::vector<CampaignCase> cases;
  std::vector<ControllerKind> controllers;
  std::vector<CampaignMetrics> metrics;  // case-major: metrics[case * controllers.size() + controller]
  std::vector<SteadyDemand> demand;      // per case
  double simulated_s = 0.0;
  double wall_time_s = 0.0;

  [[nodiscard]] const CampaignMetrics& at(std::size_t c, std::size_t k) const {
    return metrics[c * controllers.size() + k];
  }
};

// Throws (ConfigError for a bad scenario file, runtime_error from a run) after all workers stopped.
[[nodiscard]] CampaignResult run_campaign(const SimSetup& nominal, const CampaignOptions& options);

// One distribution: over the cases where the metric is defined.
struct Distribution {
  std::size_t n = 0;
  double median = 0.0;
  double p95 = 0.0;  // linear interpolation between order statistics (numpy's default)
  double max = 0.0;
};
[[nodiscard]] Distribution distribution(std::vector<double> values);

// kStraightRateLimited is reported beside the others and has no target.
enum class CampaignMetric : std::uint8_t { kSteadyOffset, kPeakError, kStraightSwaRate, kStraightRateLimited };
[[nodiscard]] const char* to_string(CampaignMetric m) noexcept;
[[nodiscard]] Distribution metric_distribution(const CampaignResult& r, std::size_t controller, CampaignMetric m);

struct CampaignTarget {
  std::string target;
  std::string measured;
  bool met = false;
};
// lqr's targets: p95 steady offset <= 15 mm, p95 peak error after 5 s <= 0.12 m, p95 rms command rate on the
// straight <= 3 deg/s, 0 limit violations, and below every other controller's p95 on each metric.
[[nodiscard]] std::vector<CampaignTarget> campaign_targets(const CampaignResult& r);

// campaign.json: the ranges, every case with every controller's metrics, the distributions and the targets.
// No wall time: the same seed gives the same bytes.
[[nodiscard]] std::string campaign_json(const CampaignResult& r, const SimSetup& nominal);
[[nodiscard]] std::string campaign_markdown(const CampaignResult& r);

}  // namespace latctl::sim
