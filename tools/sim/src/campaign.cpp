// The robustness campaign: drawing the cases, running every controller on each, the distributions and reports.
#include "latctl/sim/campaign.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <mutex>
#include <random>
#include <thread>

#include "latctl/core/outputs.hpp"
#include "latctl/core/types.hpp"
#include "latctl/plant/road.hpp"
#include "latctl/plant/tyre.hpp"
#include "latctl/sim/report.hpp"

namespace latctl::sim {

namespace {

constexpr double kAirDensity_kgpm3 = 1.2;
constexpr double kStraightNoiseDuration_s = 15.0;
constexpr double kConstantRoadDuration_s = 25.0;
constexpr double kSteadyWindow_s = 10.0;  // the constant roads' last 10 s
constexpr double kStartS_m = 20.0;
constexpr double kRoadMargin_m = 200.0;  // beyond the last metre driven: the camera's view and more

// The per-case stream: SplitMix64 of (seed, index) seeds a std::mt19937_64 (whose sequence the standard fixes),
// and uniforms are made from 53 of its bits here, not by a library distribution (implementation-defined).
class CaseRng {
 public:
  CaseRng(std::uint64_t seed, std::uint64_t index) : engine_(mix(seed, index)) {}
  double uniform() { return (static_cast<double>(engine_() >> 11) + 0.5) * 0x1.0p-53; }
  double in(const double (&range)[2]) { return range[0] + (range[1] - range[0]) * uniform(); }
  double symmetric(double bound) { return bound * (2.0 * uniform() - 1.0); }
  bool coin() { return uniform() < 0.5; }
  std::uint64_t bits() { return engine_(); }

 private:
  static std::uint64_t mix(std::uint64_t seed, std::uint64_t index) {
    std::uint64_t z = seed * 0x9E3779B97F4A7C15ULL + index + 0x632BE59BD9B4E019ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  std::mt19937_64 engine_;
};

std::string fmt(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

plant::Scenario constant_road(const std::string& name, const std::string& description, double curvature_per_m,
                              double speed_mps, std::uint64_t seed) {
  plant::Scenario sc;
  sc.name = name;
  sc.description = description;
  sc.path = "(campaign)";
  sc.duration_s = kConstantRoadDuration_s;
  sc.seed = seed;
  const double length = kStartS_m + speed_mps * kConstantRoadDuration_s + kRoadMargin_m;
  if (curvature_per_m == 0.0) {
    sc.segments = {{plant::SegmentKind::kStraight, length, 0.0, 0.0}};
  } else {
    sc.segments = {{plant::SegmentKind::kArc, length, curvature_per_m, curvature_per_m}};
  }
  sc.speed = plant::SpeedProfile({0.0}, {speed_mps});
  sc.initial.s_m = kStartS_m;
  sc.steady_state = plant::SteadyStateWindow{kStartS_m + speed_mps * (kConstantRoadDuration_s - kSteadyWindow_s),
                                             kStartS_m + speed_mps * kConstantRoadDuration_s};
  return sc;
}

}  // namespace

const CampaignRanges& campaign_ranges() noexcept {
  static const CampaignRanges r{};
  return r;
}

const std::vector<std::string>& campaign_suite_roads() {
  static const std::vector<std::string> roads{"arc_r500_25mps", "clothoid_r250_25mps", "lane_loss_both",
                                              "lane_loss_left", "offset_left_20mps",   "offset_right_20mps",
                                              "s_curve_30mps",  "speed_sweep_5_35mps"};
  return roads;
}

std::vector<CampaignCase> draw_campaign(std::size_t n, std::uint64_t seed) {
  const CampaignRanges& r = campaign_ranges();
  std::vector<CampaignCase> cases;
  cases.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    CaseRng g(seed, i);
    CampaignCase c;
    c.index = i;
    c.seed = g.bits();
    // The road: 15 % straights, 40 % constant curves, 10 % lane changes, 35 % the suite's roads.
    const double road = g.uniform();
    const double u = g.uniform();
    const bool left = g.coin();
    if (road < 0.15) {
      c.road = "straight";
      c.speed_mps = r.straight_speed_mps[0] + (r.straight_speed_mps[1] - r.straight_speed_mps[0]) * u;
    } else if (road < 0.55) {
      // From R 100 m at 15 m/s to R 800 m at 33 m/s: radius log-uniform, speed along with it (a_y 1.4-2.3 m/s^2).
      c.road = "curve";
      // exp(u log 8), not pow: exp and log round alike on amd64 and aarch64, pow is not known to.
      c.radius_m = (left ? 1.0 : -1.0) * 100.0 * std::exp(u * std::log(8.0));
      c.speed_mps = 15.0 + 18.0 * u;
    } else if (road < 0.65) {
      c.road = "lane_change";
      c.speed_mps = r.lane_change_speed_mps[0] + (r.lane_change_speed_mps[1] - r.lane_change_speed_mps[0]) * u;
      c.lane_change_accel_mps2 = (left ? 1.0 : -1.0) * g.in(r.lane_change_accel_mps2);
    } else {
      const auto& roads = campaign_suite_roads();
      const auto k = std::min(roads.size() - 1, static_cast<std::size_t>(u * static_cast<double>(roads.size())));
      c.road = roads[k];
    }
    c.mass_scale = g.in(r.mass_scale);
    c.yaw_inertia_scale = g.in(r.yaw_inertia_scale);
    c.cf_scale = g.in(r.cornering_stiffness_scale);
    c.cr_scale = g.in(r.cornering_stiffness_scale);
    c.friction = g.in(r.friction);
    c.tyre_shape_c = g.in(r.tyre_shape_c);
    c.tyre_curvature_e = g.in(r.tyre_curvature_e);
    c.eps_delay_s = g.in(r.eps_delay_s);
    c.eps_bandwidth_hz = g.in(r.eps_bandwidth_hz);
    c.camera_rate_hz = g.in(r.camera_rate_hz);
    c.camera_latency_s = g.in(r.camera_latency_s);
    c.camera_c0_noise_m = g.in(r.camera_c0_noise_m);
    c.camera_c1_noise_rad = g.in(r.camera_c1_noise_rad);
    c.camera_c2_noise_per_m = g.in(r.camera_c2_noise_per_m);
    c.camera_c3_noise_per_m2 = g.in(r.camera_c3_noise_per_m2);
    c.yaw_rate_noise_rad_s = g.in(r.yaw_rate_noise_rad_s);
    c.yaw_rate_bias_rad_s = g.symmetric(r.yaw_rate_bias_rad_s);
    c.swa_offset_deg = g.symmetric(r.swa_offset_deg);
    const double wind = g.in(r.crosswind_speed_mps);
    c.crosswind_force_n = (g.coin() ? 1.0 : -1.0) * 0.5 * kAirDensity_kgpm3 * r.crosswind_cy_area_m2 * wind * wind;
    c.crosswind_arm_m = g.in(r.crosswind_arm_m);
    c.bank_percent = g.symmetric(r.bank_percent);
    c.straight_speed_mps = g.in(r.straight_speed_mps);
    cases.push_back(c);
  }
  return cases;
}

namespace {

core::VehicleParams case_car(const core::VehicleParams& nominal, const CampaignCase& c) noexcept {
  core::VehicleParams car = nominal;
  car.mass_kg *= c.mass_scale;
  car.yaw_inertia_kgm2 *= c.yaw_inertia_scale;
  car.cf_axle_n_per_rad *= c.cf_scale;
  car.cr_axle_n_per_rad *= c.cr_scale;
  return car;
}

}  // namespace

double case_understeer_gradient(const core::VehicleParams& nominal, const CampaignCase& c) noexcept {
  return case_car(nominal, c).understeer_gradient();
}

std::optional<double> case_critical_speed_mps(const core::VehicleParams& nominal, const CampaignCase& c) noexcept {
  const core::VehicleParams car = case_car(nominal, c);
  const double kv = car.understeer_gradient();
  if (!(kv < 0.0)) return std::nullopt;
  return std::sqrt(car.wheelbase_m() / -kv);
}

namespace {

// One axle's tyre on the rising side of its curve, found once: the force rises monotonically up to the peak, which
// a scan to 1 rad places to 0.5 mrad.
struct RisingSide {
  explicit RisingSide(const plant::AxleTyre& t) : tyre(t) {
    for (int i = 1; i <= 2000; ++i) {
      const double a = 1e-3 * i * 0.5;
      const double fa = tyre.force_n(a);
      if (fa > peak_force) {
        peak_force = fa;
        peak_slip = a;
      }
    }
  }

  // The slip angle at which the tyre gives `force_n` (bisection below the peak); empty beyond the peak force.
  [[nodiscard]] std::optional<double> slip_for(double force_n) const {
    const double f = std::fabs(force_n);
    if (!(f <= peak_force)) return std::nullopt;
    double lo = 0.0;
    double hi = peak_slip;
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      (tyre.force_n(mid) < f ? lo : hi) = mid;
    }
    return std::copysign(0.5 * (lo + hi), force_n);
  }

  plant::AxleTyre tyre;
  double peak_slip = 0.0;
  double peak_force = 0.0;
};

}  // namespace

SteadyDemand steady_demand(const SimSetup& nominal, const CampaignCase& c) {
  SteadyDemand d;
  if (c.road != "curve" && c.road != "straight") return d;
  d.constant_road = true;
  const SimSetup s = case_setup(nominal, c, true);
  const core::VehicleParams car = s.plant_vehicle.value_or(s.vehicle);
  const double v = c.speed_mps;
  const double kappa = c.road == "curve" ? 1.0 / c.radius_m : 0.0;
  const double r = v * kappa;
  const double l = car.wheelbase_m();
  const double weight = car.mass_kg * core::kGravity_mps2;
  const RisingSide front(plant::AxleTyre(car.cf_axle_n_per_rad, weight * car.lr_m / l, c.friction, s.plant.tyre));
  const RisingSide rear(plant::AxleTyre(car.cr_axle_n_per_rad, weight * car.lf_m / l, c.friction, s.plant.tyre));
  // Steady state of the plant's equations (single_track.cpp) with vy' = r' = 0: the axle forces that balance the
  // centripetal force, the side wind and the bank's gravity, and the yaw moments.
  const plant::SideLoad& load = s.plant.side_load;
  const double lateral_n = car.mass_kg * (v * r - load.gravity_lateral_mps2()) - load.crosswind_force_n;
  const double front_lateral_n = (car.lr_m * lateral_n - load.crosswind_arm_m * load.crosswind_force_n) / l;
  const double rear_n = (car.lf_m * lateral_n + load.crosswind_arm_m * load.crosswind_force_n) / l;
  const std::optional<double> rear_slip = rear.slip_for(rear_n);
  if (!rear_slip) {
    d.beyond_friction = true;
  } else {
    // rear slip = -atan((vy - lr r) / v); front slip = delta - atan((vy + lf r) / v); the front force's lateral
    // part is F cos(delta), so three passes settle delta (cos delta differs from 1 by < 1e-3 here).
    const double vy = car.lr_m * r - v * std::tan(*rear_slip);
    d.vy_mps = vy;
    double delta = 0.0;
    for (int pass = 0; pass < 3 && !d.beyond_friction; ++pass) {
      const std::optional<double> front_slip = front.slip_for(front_lateral_n / std::cos(delta));
      if (!front_slip) {
        d.beyond_friction = true;
      } else {
        delta = *front_slip + std::atan((vy + car.lf_m * r) / v);
      }
    }
    if (!d.beyond_friction) {
      d.swa_cmd_deg = (delta * car.steering_ratio + s.plant.steering.angle_sensor_offset_rad) * core::kDegPerRad;
    }
  }
  const plant::Scenario road = case_scenario(c, nullptr);
  d.angle_limit_deg = limit_model_for(s, road).angle_deg(v);
  return d;
}

SimSetup case_setup(const SimSetup& nominal, const CampaignCase& c, bool with_disturbances) {
  SimSetup s = nominal;
  s.plant_vehicle = case_car(nominal.vehicle, c);
  plant::PlantParams& p = s.plant;
  p.friction_coefficient = c.friction;
  p.tyre.shape_factor_c = c.tyre_shape_c;
  p.tyre.curvature_factor_e = c.tyre_curvature_e;
  p.steering.transport_delay_s = c.eps_delay_s;
  p.steering.natural_frequency_hz = c.eps_bandwidth_hz;
  p.camera.rate_hz = c.camera_rate_hz;
  p.camera.latency_s = c.camera_latency_s;
  p.camera.c0_noise_std_m = c.camera_c0_noise_m;
  p.camera.c1_noise_std_rad = c.camera_c1_noise_rad;
  p.camera.c2_noise_std_per_m = c.camera_c2_noise_per_m;
  p.camera.c3_noise_std_per_m2 = c.camera_c3_noise_per_m2;
  p.motion.yaw_rate_noise_std_rad_s = c.yaw_rate_noise_rad_s;
  p.motion.yaw_rate_bias_rad_s = with_disturbances ? c.yaw_rate_bias_rad_s : 0.0;
  p.steering.angle_sensor_offset_rad = with_disturbances ? c.swa_offset_deg * core::kRadPerDeg : 0.0;
  p.side_load.crosswind_force_n = with_disturbances ? c.crosswind_force_n : 0.0;
  p.side_load.crosswind_arm_m = c.crosswind_arm_m;
  p.side_load.bank_slope = with_disturbances ? 0.01 * c.bank_percent : 0.0;
  // The integrator measures the camera's latency on the car and configures it; nothing else is retuned.
  s.controller.camera_latency_s = c.camera_latency_s;
  return s;
}

plant::Scenario case_scenario(const CampaignCase& c, const plant::Scenario* suite_road) {
  if (c.road == "straight") return constant_road("straight", "campaign straight", 0.0, c.speed_mps, c.seed);
  if (c.road == "curve") {
    return constant_road("curve", "campaign constant curve", 1.0 / c.radius_m, c.speed_mps, c.seed);
  }
  if (c.road == "lane_change") {
    // Four clothoids 0 -> k -> 0 -> -k -> 0 of length L each move the centre line 2 k L^2 sideways: one lane width
    // (3.6 m) with k = a / v^2. It starts 6 s in, after the transient the metrics leave out.
    plant::Scenario sc;
    sc.name = "lane_change";
    sc.description = "campaign lane change";
    sc.path = "(campaign)";
    sc.seed = c.seed;
    const double v = c.speed_mps;
    const double k = c.lane_change_accel_mps2 / (v * v);
    const double l = std::sqrt(0.5 * sc.lane_width_m / std::fabs(k));
    const double lead = kStartS_m + 6.0 * v;
    plant::RoadBuilder b;
    b.straight(lead).clothoid_to(l, k).clothoid_to(l, 0.0).clothoid_to(l, -k).clothoid_to(l, 0.0);
    b.straight(6.0 * v + kRoadMargin_m);
    sc.segments = b.segments();
    sc.duration_s = 12.0 + 4.0 * l / v;
    sc.speed = plant::SpeedProfile({0.0}, {v});
    sc.initial.s_m = kStartS_m;
    return sc;
  }
  if (suite_road == nullptr) throw std::logic_error("campaign: the suite road " + c.road + " was not loaded");
  plant::Scenario sc = *suite_road;
  sc.seed = c.seed;
  return sc;
}

plant::Scenario straight_noise_scenario(const CampaignCase& c) {
  plant::Scenario sc = constant_road("straight_noise", "campaign noise-only straight", 0.0, c.straight_speed_mps,
                                     c.seed ^ 0x5DEECE66DULL);
  sc.duration_s = kStraightNoiseDuration_s;
  sc.steady_state.reset();
  return sc;
}

double command_rate_rms_deg_s(const std::vector<TraceRow>& rows, double from_s) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    if (rows[k].t_s < from_s - 1e-9) continue;
    const double dt = rows[k].t_s - rows[k - 1].t_s;
    if (!(dt > 0.0)) continue;
    const double rate = (rows[k].swa_cmd_ctrl_deg - rows[k - 1].swa_cmd_ctrl_deg) / dt;
    sum += rate * rate;
    ++n;
  }
  return n > 0 ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
}

namespace {

bool at_angle_limit(const TraceRow& r, const LimitModel& limits) {
  return std::fabs(r.swa_cmd_ctrl_deg) >= limits.angle_deg(r.speed_bus_mps) - kAngleLimitBand_deg;
}

// What one walk over a run's trace from kCampaignTransient_s on counts.
struct TraceCounts {
  std::size_t rows = 0;
  std::size_t steering = 0;      // cycles with the steering request set
  std::size_t at_limit = 0;      // of those, with the command in the angle band
  std::size_t rate_limited = 0;  // of those, with limit_active set and the command short of the angle band
  double peak_error_m = 0.0;
};

TraceCounts count_trace(const std::vector<TraceRow>& rows, const LimitModel& limits) {
  TraceCounts n;
  for (const TraceRow& r : rows) {
    if (r.t_s < kCampaignTransient_s - 1e-9) continue;
    ++n.rows;
    n.peak_error_m = std::max(n.peak_error_m, std::fabs(r.e_lat_true_m));
    if (!r.steer_request) continue;
    ++n.steering;
    if (at_angle_limit(r, limits)) {
      ++n.at_limit;
    } else if ((r.fault_bits & core::fault_bit::limit_active) != 0) {
      ++n.rate_limited;
    }
  }
  return n;
}

double share(std::size_t part, std::size_t whole) {
  return whole > 0 ? static_cast<double>(part) / static_cast<double>(whole) : 0.0;
}

}  // namespace

double rate_limited_share(const std::vector<TraceRow>& rows, const LimitModel& limits) {
  const TraceCounts n = count_trace(rows, limits);
  return share(n.rate_limited, n.steering);
}

CampaignMetrics campaign_metrics(const RunResult& road, const RunResult& straight, const LimitModel& limits) {
  CampaignMetrics m;
  const TraceCounts on_road = count_trace(road.trace, limits);
  m.angle_limited_share = share(on_road.at_limit, on_road.steering);
  m.steering_share = share(on_road.steering, on_road.rows);
  m.rate_limited_share = share(on_road.rate_limited, on_road.steering);
  m.peak_error_m = on_road.peak_error_m;
  if (road.summary.steady_state_mean_lateral_error_m) {
    m.steady_offset_m = std::fabs(*road.summary.steady_state_mean_lateral_error_m);
  }
  m.straight_swa_rate_rms_deg_s = command_rate_rms_deg_s(straight.trace, kCampaignTransient_s);
  m.straight_rate_limited_share = rate_limited_share(straight.trace, limits);
  m.limit_violations = road.summary.limit_violations + straight.summary.limit_violations;
  return m;
}

CaseOutcome case_outcome(const CampaignMetrics& m, double understeer_gradient) noexcept {
  if (m.peak_error_m <= kPeakTarget_m) return CaseOutcome::kHeld;
  if (m.steering_share < kAngleLimitedShare) return CaseOutcome::kNotSteering;
  if (m.angle_limited_share >= kLimitShapedShare) return CaseOutcome::kAtAngleLimit;
  return understeer_gradient < 0.0 ? CaseOutcome::kOversteer : CaseOutcome::kUndersteer;
}

const char* to_string(CaseOutcome o) noexcept {
  switch (o) {
    case CaseOutcome::kHeld: return "held";
    case CaseOutcome::kNotSteering: return "not_steering";
    case CaseOutcome::kAtAngleLimit: return "at_angle_limit";
    case CaseOutcome::kOversteer: return "oversteer";
    case CaseOutcome::kUndersteer: return "understeer";
  }
  return "?";
}

CampaignCaseRuns run_campaign_case(const SimSetup& nominal, const CampaignCase& c, ControllerKind k) {
  std::optional<plant::Scenario> suite;
  for (const std::string& name : campaign_suite_roads()) {
    if (name == c.road) suite = plant::load_scenario_file(plant::resolve_scenario(name));
  }
  const plant::Scenario road = case_scenario(c, suite ? &*suite : nullptr);
  const plant::Scenario straight = straight_noise_scenario(c);
  CampaignCaseRuns r;
  r.limits = limit_model_for(case_setup(nominal, c, true), road);
  r.road = run_scenario(case_setup(nominal, c, true), road, k, c.seed);
  r.straight = run_scenario(case_setup(nominal, c, false), straight, k, straight.seed);
  return r;
}

CampaignResult run_campaign(const SimSetup& nominal, const CampaignOptions& options) {
  const auto wall0 = std::chrono::steady_clock::now();
  CampaignResult out;
  out.seed = options.seed;
  out.cases = draw_campaign(options.cases, options.seed);
  out.controllers = options.controllers;
  const std::size_t nk = out.controllers.size();
  const std::size_t total = out.cases.size() * nk;
  out.metrics.resize(total);

  // The suite's roads, loaded once.
  std::vector<plant::Scenario> suite_roads;
  for (const std::string& name : campaign_suite_roads()) {
    suite_roads.push_back(plant::load_scenario_file(plant::resolve_scenario(name)));
  }
  auto suite_road = [&](const CampaignCase& c) -> const plant::Scenario* {
    const auto& names = campaign_suite_roads();
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == c.road) return &suite_roads[i];
    }
    return nullptr;
  };
  out.demand.reserve(out.cases.size());
  for (const CampaignCase& c : out.cases) out.demand.push_back(steady_demand(nominal, c));
  std::vector<plant::Scenario> road_of(out.cases.size());
  std::vector<plant::Scenario> straight_of(out.cases.size());
  for (std::size_t i = 0; i < out.cases.size(); ++i) {
    road_of[i] = case_scenario(out.cases[i], suite_road(out.cases[i]));
    straight_of[i] = straight_noise_scenario(out.cases[i]);
  }

  // Longest runs first, so that the workers finish together; the results go to fixed slots.
  std::vector<std::size_t> order(total);
  for (std::size_t i = 0; i < total; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return road_of[a / nk].duration_s > road_of[b / nk].duration_s;
  });
  std::vector<double> simulated(total, 0.0);
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto worker = [&] {
    for (;;) {
      const std::size_t slot = next.fetch_add(1);
      if (slot >= total) return;
      const std::size_t i = order[slot];
      const CampaignCase& c = out.cases[i / nk];
      const ControllerKind k = out.controllers[i % nk];
      try {
        const SimSetup disturbed = case_setup(nominal, c, true);
        const RunResult road = run_scenario(disturbed, road_of[i / nk], k, c.seed);
        const RunResult straight =
            run_scenario(case_setup(nominal, c, false), straight_of[i / nk], k, straight_of[i / nk].seed);
        out.metrics[i] = campaign_metrics(road, straight, limit_model_for(disturbed, road_of[i / nk]));
        out.metrics[i].outcome = case_outcome(out.metrics[i], case_understeer_gradient(nominal.vehicle, c));
        simulated[i] = road.summary.duration_s + straight.summary.duration_s;
      } catch (const std::exception& e) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) {
          error = std::make_exception_ptr(std::runtime_error("campaign case " + std::to_string(c.index) + " (" +
                                                             c.road + ", " + to_string(k) + "): " + e.what()));
        }
        next.store(total);
      }
    }
  };
  const auto runs = static_cast<unsigned>(std::max<std::size_t>(total, 1));
  const unsigned jobs = std::max(1U, std::min<unsigned>(options.jobs, runs));
  std::vector<std::thread> threads;
  for (unsigned j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  for (double s : simulated) out.simulated_s += s;
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

Distribution distribution(std::vector<double> values) {
  Distribution d;
  d.n = values.size();
  if (values.empty()) return d;
  std::sort(values.begin(), values.end());
  auto quantile = [&](double q) {
    const double pos = q * static_cast<double>(values.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, values.size() - 1);
    return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
  };
  d.median = quantile(0.5);
  d.p95 = quantile(0.95);
  d.max = values.back();
  return d;
}

const char* to_string(CampaignMetric m) noexcept {
  switch (m) {
    case CampaignMetric::kSteadyOffset: return "steady_offset_m";
    case CampaignMetric::kPeakError: return "peak_error_after_5s_m";
    case CampaignMetric::kStraightSwaRate: return "straight_swa_rate_rms_deg_s";
    case CampaignMetric::kStraightRateLimited: return "straight_rate_limited_share";
  }
  return "?";
}

Distribution metric_distribution(const CampaignResult& r, std::size_t k, CampaignMetric m) {
  std::vector<double> v;
  for (std::size_t c = 0; c < r.cases.size(); ++c) {
    const CampaignMetrics& x = r.at(c, k);
    switch (m) {
      case CampaignMetric::kSteadyOffset:
        if (x.steady_offset_m) v.push_back(*x.steady_offset_m);
        break;
      case CampaignMetric::kPeakError: v.push_back(x.peak_error_m); break;
      case CampaignMetric::kStraightSwaRate: v.push_back(x.straight_swa_rate_rms_deg_s); break;
      case CampaignMetric::kStraightRateLimited: v.push_back(x.straight_rate_limited_share); break;
    }
  }
  return distribution(std::move(v));
}

namespace {

constexpr CampaignMetric kMetrics[] = {CampaignMetric::kSteadyOffset, CampaignMetric::kPeakError,
                                       CampaignMetric::kStraightSwaRate, CampaignMetric::kStraightRateLimited};

struct MetricInfo {
  const char* title;
  const char* unit;
  double scale;  // for the tables (mm for the offsets)
  int decimals;
  double target;  // lqr's bound on p95 (in the metric's SI unit); NaN: reported without a target
};

MetricInfo info(CampaignMetric m) {
  switch (m) {
    case CampaignMetric::kSteadyOffset: return {"steady offset", "mm", 1000.0, 1, 0.015};
    case CampaignMetric::kPeakError: return {"peak error after 5 s", "m", 1.0, 3, kPeakTarget_m};
    case CampaignMetric::kStraightSwaRate: return {"rms command rate, noise-only straight", "deg/s", 1.0, 2, 3.0};
    case CampaignMetric::kStraightRateLimited:
      return {"rate limiter active, noise-only straight", "% of steering cycles", 100.0, 1,
              std::numeric_limits<double>::quiet_NaN()};
  }
  return {"?", "", 1.0, 3, 0.0};
}

std::uint64_t violations(const CampaignResult& r, std::size_t k, std::size_t* cases_with = nullptr) {
  std::uint64_t total = 0;
  std::size_t with = 0;
  for (std::size_t c = 0; c < r.cases.size(); ++c) {
    total += r.at(c, k).limit_violations;
    if (r.at(c, k).limit_violations > 0) ++with;
  }
  if (cases_with) *cases_with = with;
  return total;
}

// The cases in which controller k's metrics satisfy `pred`.
template <class Pred>
std::size_t cases_where(const CampaignResult& r, std::size_t k, Pred pred) {
  std::size_t n = 0;
  for (std::size_t c = 0; c < r.cases.size(); ++c) {
    if (pred(r.at(c, k))) ++n;
  }
  return n;
}

std::size_t angle_limited_cases(const CampaignResult& r, std::size_t k) {
  return cases_where(r, k, [](const CampaignMetrics& m) { return m.angle_limited_share > kAngleLimitedShare; });
}

std::size_t not_steering_cases(const CampaignResult& r, std::size_t k) {
  return cases_where(r, k, [](const CampaignMetrics& m) { return m.steering_share < kAngleLimitedShare; });
}

constexpr CaseOutcome kOutcomes[] = {CaseOutcome::kHeld, CaseOutcome::kNotSteering, CaseOutcome::kAtAngleLimit,
                                     CaseOutcome::kOversteer, CaseOutcome::kUndersteer};

std::size_t outcome_cases(const CampaignResult& r, std::size_t k, CaseOutcome o) {
  return cases_where(r, k, [o](const CampaignMetrics& m) { return m.outcome == o; });
}

const char* outcome_title(CaseOutcome o) {
  switch (o) {
    case CaseOutcome::kHeld: return "peak error after 5 s within 0.12 m";
    case CaseOutcome::kNotSteering: return "beyond it: steering < 50 % of the time";
    case CaseOutcome::kAtAngleLimit: return "beyond it: at the angle limit in >= 10 % of steering cycles";
    case CaseOutcome::kOversteer: return "beyond it: the rest, oversteering cars";
    case CaseOutcome::kUndersteer: return "beyond it: the rest, understeering cars";
  }
  return "?";
}

// Cases on a constant road; with beyond_limits, those of them no law can hold within the limits.
std::size_t constant_roads(const CampaignResult& r, bool beyond_limits) {
  std::size_t n = 0;
  for (const SteadyDemand& d : r.demand) {
    if (d.constant_road && (!beyond_limits || d.beyond_limits())) ++n;
  }
  return n;
}

std::optional<std::size_t> index_of(const CampaignResult& r, ControllerKind k) {
  for (std::size_t i = 0; i < r.controllers.size(); ++i) {
    if (r.controllers[i] == k) return i;
  }
  return std::nullopt;
}

}  // namespace

std::vector<CampaignTarget> campaign_targets(const CampaignResult& r) {
  std::vector<CampaignTarget> t;
  const std::optional<std::size_t> lqr = index_of(r, ControllerKind::kLqr);
  if (!lqr) return t;
  for (CampaignMetric m : kMetrics) {
    const MetricInfo mi = info(m);
    const Distribution d = metric_distribution(r, *lqr, m);
    if (d.n == 0 || std::isnan(mi.target)) continue;
    char bound[64];
    std::snprintf(bound, sizeof bound, "%g", mi.target * mi.scale);
    t.push_back({std::string("p95 ") + mi.title + " <= " + bound + " " + mi.unit,
                 fmt(d.p95 * mi.scale, mi.decimals) + " " + mi.unit, d.p95 <= mi.target});
    for (std::size_t k = 0; k < r.controllers.size(); ++k) {
      if (k == *lqr) continue;
      const Distribution b = metric_distribution(r, k, m);
      if (b.n == 0) continue;
      t.push_back({std::string("p95 ") + mi.title + " below " + to_string(r.controllers[k]) + "'s (" +
                       fmt(b.p95 * mi.scale, mi.decimals) + " " + mi.unit + ")",
                   fmt(d.p95 * mi.scale, mi.decimals) + " " + mi.unit, d.p95 < b.p95});
    }
  }
  std::size_t with = 0;
  const std::uint64_t v = violations(r, *lqr, &with);
  t.push_back({"limit violations = 0", std::to_string(v) + " (in " + std::to_string(with) + " cases)", v == 0});
  return t;
}

std::string campaign_json(const CampaignResult& r, const SimSetup& nominal) {
  const CampaignRanges& g = campaign_ranges();
  config::JsonWriter w = summary_writer();
  w.begin_object();
  w.key("vehicle").value(nominal.vehicle_name);
  w.key("vehicle_file").value(nominal.vehicle_path);
  w.key("seed").value(r.seed);
  w.key("cases").value(static_cast<std::uint64_t>(r.cases.size()));
  w.key("controllers").begin_array();
  for (ControllerKind k : r.controllers) w.value(to_string(k));
  w.end_array();
  w.key("simulated_s").value(r.simulated_s);
  w.key("transient_s").value(kCampaignTransient_s);
  w.key("angle_limit_band_deg").value(kAngleLimitBand_deg);
  w.key("angle_limited_share").value(kAngleLimitedShare);
  w.key("ranges").begin_object();
  auto range = [&](const char* name, const double(&x)[2]) {
    w.key(name).begin_array().value(x[0]).value(x[1]).end_array();
  };
  range("mass_scale", g.mass_scale);
  range("yaw_inertia_scale", g.yaw_inertia_scale);
  range("cornering_stiffness_scale", g.cornering_stiffness_scale);
  range("friction", g.friction);
  range("tyre_shape_c", g.tyre_shape_c);
  range("tyre_curvature_e", g.tyre_curvature_e);
  range("eps_delay_s", g.eps_delay_s);
  range("eps_bandwidth_hz", g.eps_bandwidth_hz);
  range("camera_rate_hz", g.camera_rate_hz);
  range("camera_latency_s", g.camera_latency_s);
  range("camera_c0_noise_m", g.camera_c0_noise_m);
  range("camera_c1_noise_rad", g.camera_c1_noise_rad);
  range("camera_c2_noise_per_m", g.camera_c2_noise_per_m);
  range("camera_c3_noise_per_m2", g.camera_c3_noise_per_m2);
  range("yaw_rate_noise_rad_s", g.yaw_rate_noise_rad_s);
  w.key("yaw_rate_bias_rad_s_abs_max").value(g.yaw_rate_bias_rad_s);
  w.key("swa_offset_deg_abs_max").value(g.swa_offset_deg);
  range("crosswind_speed_mps", g.crosswind_speed_mps);
  w.key("crosswind_cy_area_m2").value(g.crosswind_cy_area_m2);
  range("crosswind_arm_m", g.crosswind_arm_m);
  w.key("bank_percent_abs_max").value(g.bank_percent);
  range("straight_speed_mps", g.straight_speed_mps);
  range("lane_change_speed_mps", g.lane_change_speed_mps);
  range("lane_change_accel_mps2", g.lane_change_accel_mps2);
  w.end_object();

  w.key("constant_roads").value(static_cast<std::uint64_t>(constant_roads(r, false)));
  w.key("constant_roads_beyond_limits").value(static_cast<std::uint64_t>(constant_roads(r, true)));
  w.key("summary").begin_object();
  for (std::size_t k = 0; k < r.controllers.size(); ++k) {
    w.key(to_string(r.controllers[k])).begin_object();
    for (CampaignMetric m : kMetrics) {
      const Distribution d = metric_distribution(r, k, m);
      w.key(to_string(m)).begin_object();
      w.key("n").value(static_cast<std::uint64_t>(d.n));
      w.key("median").value(d.median);
      w.key("p95").value(d.p95);
      w.key("max").value(d.max);
      w.end_object();
    }
    std::size_t with = 0;
    const std::uint64_t v = violations(r, k, &with);
    w.key("limit_violations").value(v);
    w.key("cases_with_limit_violations").value(static_cast<std::uint64_t>(with));
    w.key("cases_held_at_angle_limit").value(static_cast<std::uint64_t>(angle_limited_cases(r, k)));
    w.key("cases_mostly_not_steering").value(static_cast<std::uint64_t>(not_steering_cases(r, k)));
    w.key("cases_by_outcome").begin_object();
    for (CaseOutcome o : kOutcomes) w.key(to_string(o)).value(static_cast<std::uint64_t>(outcome_cases(r, k, o)));
    w.end_object();
    w.end_object();
  }
  w.end_object();

  w.key("targets").begin_array();
  for (const CampaignTarget& t : campaign_targets(r)) {
    w.begin_object();
    w.key("controller").value("lqr");
    w.key("target").value(t.target);
    w.key("measured").value(t.measured);
    w.key("met").value(t.met);
    w.end_object();
  }
  w.end_array();

  w.key("case_list").begin_array();
  for (std::size_t c = 0; c < r.cases.size(); ++c) {
    const CampaignCase& x = r.cases[c];
    w.begin_object();
    w.key("index").value(static_cast<std::uint64_t>(x.index));
    w.key("seed").value(x.seed);
    w.key("road").value(x.road);
    w.key("speed_mps").value(x.speed_mps);
    w.key("radius_m").value(x.radius_m);
    w.key("lane_change_accel_mps2").value(x.lane_change_accel_mps2);
    w.key("mass_scale").value(x.mass_scale);
    w.key("yaw_inertia_scale").value(x.yaw_inertia_scale);
    w.key("cf_scale").value(x.cf_scale);
    w.key("cr_scale").value(x.cr_scale);
    w.key("friction").value(x.friction);
    w.key("tyre_shape_c").value(x.tyre_shape_c);
    w.key("tyre_curvature_e").value(x.tyre_curvature_e);
    w.key("eps_delay_s").value(x.eps_delay_s);
    w.key("eps_bandwidth_hz").value(x.eps_bandwidth_hz);
    w.key("camera_rate_hz").value(x.camera_rate_hz);
    w.key("camera_latency_s").value(x.camera_latency_s);
    w.key("camera_c0_noise_m").value(x.camera_c0_noise_m);
    w.key("camera_c1_noise_rad").value(x.camera_c1_noise_rad);
    w.key("camera_c2_noise_per_m").value(x.camera_c2_noise_per_m);
    w.key("camera_c3_noise_per_m2").value(x.camera_c3_noise_per_m2);
    w.key("yaw_rate_noise_rad_s").value(x.yaw_rate_noise_rad_s);
    w.key("yaw_rate_bias_rad_s").value(x.yaw_rate_bias_rad_s);
    w.key("swa_offset_deg").value(x.swa_offset_deg);
    w.key("crosswind_force_n").value(x.crosswind_force_n);
    w.key("crosswind_arm_m").value(x.crosswind_arm_m);
    w.key("bank_percent").value(x.bank_percent);
    w.key("straight_speed_mps").value(x.straight_speed_mps);
    w.key("understeer_gradient_rad_per_mps2").value(case_understeer_gradient(nominal.vehicle, x));
    w.key("critical_speed_mps").value(case_critical_speed_mps(nominal.vehicle, x));
    if (c < r.demand.size() && r.demand[c].constant_road) {
      const SteadyDemand& dm = r.demand[c];
      w.key("steady_demand").begin_object();
      w.key("swa_cmd_deg").value(dm.beyond_friction ? std::optional<double>() : std::optional<double>(dm.swa_cmd_deg));
      w.key("angle_limit_deg").value(dm.angle_limit_deg);
      w.key("beyond_friction").value(dm.beyond_friction);
      w.key("beyond_limits").value(dm.beyond_limits());
      w.end_object();
    }
    w.key("results").begin_object();
    for (std::size_t k = 0; k < r.controllers.size(); ++k) {
      const CampaignMetrics& m = r.at(c, k);
      w.key(to_string(r.controllers[k])).begin_object();
      w.key("steady_offset_m").value(m.steady_offset_m);
      w.key("peak_error_after_5s_m").value(m.peak_error_m);
      w.key("straight_swa_rate_rms_deg_s").value(m.straight_swa_rate_rms_deg_s);
      w.key("limit_violations").value(m.limit_violations);
      w.key("angle_limited_share").value(m.angle_limited_share);
      w.key("steering_share").value(m.steering_share);
      w.key("rate_limited_share").value(m.rate_limited_share);
      w.key("straight_rate_limited_share").value(m.straight_rate_limited_share);
      w.key("outcome").value(to_string(m.outcome));
      w.end_object();
    }
    w.end_object();
    w.end_object();
  }
  w.end_array();
  w.end_object();
  return w.str();
}

std::string campaign_markdown(const CampaignResult& r) {
  std::string md = "| metric | statistic |";
  std::string rule = "|---|---|";
  for (ControllerKind k : r.controllers) {
    md += std::string(" ") + to_string(k) + " |";
    rule += "---:|";
  }
  md += "\n" + rule + "\n";
  for (CampaignMetric m : kMetrics) {
    const MetricInfo mi = info(m);
    std::vector<Distribution> d;
    for (std::size_t k = 0; k < r.controllers.size(); ++k) d.push_back(metric_distribution(r, k, m));
    const std::string name =
        std::string(mi.title) + " [" + mi.unit + "] (" + std::to_string(d.empty() ? 0 : d[0].n) + " cases)";
    for (int stat = 0; stat < 3; ++stat) {
      md.append("| ").append(name).append(" | ").append(stat == 0 ? "median" : stat == 1 ? "p95" : "max").append(" |");
      for (const Distribution& x : d) {
        const double v = stat == 0 ? x.median : stat == 1 ? x.p95 : x.max;
        // append() rather than operator+ chains: GCC 12 -O3 reports a false -Wrestrict on the latter.
        md.append(" ").append(x.n ? fmt(v * mi.scale, mi.decimals) : std::string("-")).append(" |");
      }
      md.append("\n");
    }
  }
  md += "| limit violations | total (cases) |";
  for (std::size_t k = 0; k < r.controllers.size(); ++k) {
    std::size_t with = 0;
    const std::uint64_t v = violations(r, k, &with);
    md += " " + std::to_string(v) + " (" + std::to_string(with) + ") |";
  }
  md += "\n| held at the angle limit | cases |";
  for (std::size_t k = 0; k < r.controllers.size(); ++k) md += " " + std::to_string(angle_limited_cases(r, k)) + " |";
  md += "\n| steering < 50 % of the time after 5 s | cases |";
  for (std::size_t k = 0; k < r.controllers.size(); ++k) md += " " + std::to_string(not_steering_cases(r, k)) + " |";
  md.append("\n| constant roads whose steady state lies beyond the angle limit or friction (of ")
      .append(std::to_string(constant_roads(r, false)))
      .append(") | cases |");
  for (std::size_t k = 0; k < r.controllers.size(); ++k)
    md.append(" ").append(std::to_string(constant_roads(r, true))).append(" |");
  for (CaseOutcome o : kOutcomes) {
    md.append("\n| ").append(outcome_title(o)).append(" | cases |");
    for (std::size_t k = 0; k < r.controllers.size(); ++k)
      md.append(" ").append(std::to_string(outcome_cases(r, k, o))).append(" |");
  }
  md += "\n";
  return md;
}

}  // namespace latctl::sim
