// SIL on a car's matrix (latctl sim --port): the RAV4 vehicle in closed loop on the Toyota ports, the angle port
// (STEERING_LTA) on the plant's angle servo and the torque port (STEERING_LKA, through the torque inner loop) on
// its torque EPS. Each run is judged on the truth (lane-keeping metrics against latctl's own matrix on the same
// car) and on the bus: every command frame decoded by hand and held to Toyota's documented limits (the same
// facts as the port files, written here as numbers). The inner loop's angle tracking through the torque EPS is
// measured on a 5 deg step and set beside the angle servo's. Reads opendbc's DBCs from the shared CAN data.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <variant>

#include "latctl/app/port_file.hpp"
#include "latctl/core/torque_loop.hpp"
#include "latctl/plant/plant.hpp"
#include "latctl/sim/sim_run.hpp"
#include "support/test_paths.hpp"

namespace app = latctl::app;
namespace core = latctl::core;
namespace plant = latctl::plant;
namespace sim = latctl::sim;

namespace {

int be16(const latctl::hal::CanFrame& f, std::size_t b) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>((f.data[b] << 8) | f.data[b + 1]));
}

unsigned toyota_sum(const latctl::hal::CanFrame& f) {
  unsigned sum = (f.id >> 8) + (f.id & 0xFFU) + f.len;
  for (std::size_t i = 0; i + 1 < f.len; ++i) sum += f.data[i];
  return sum & 0xFFU;
}

class PortSil : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto data = latctl::test::can_data_dir();
    if (!data) GTEST_SKIP() << latctl::test::can_data_missing_message();
    ASSERT_EQ(::setenv("LATCTL_DBC_PATH", (*data / "opendbc").c_str(), 1), 0);
  }
  static sim::SimSetup setup(const char* port) {
    sim::SimSetup s = sim::load_sim_setup(latctl::test::vehicle_config("toyota_rav4_2018").string());
    if (port != nullptr) {
      const std::string path =
          (latctl::test::source_dir() / "firmware/config/ports" / (std::string(port) + ".toml")).string();
      s.port = std::make_shared<const app::Port>(app::load_port_file(path).port);
    }
    return s;
  }
  static sim::RunResult run(const sim::SimSetup& s, const char* scenario) {
    const plant::Scenario sc = plant::load_scenario_file(plant::resolve_scenario(scenario));
    return sim::run_scenario(s, sc, sim::ControllerKind::kLqr, std::nullopt, true);
  }
};

TEST_F(PortSil, TheTorquePortKeepsTheLaneAsTheAnglePortDoesWithinToyotasLimits) {
  const sim::RunResult own = run(setup(nullptr), "arc_r500_25mps");
  const sim::RunResult lka = run(setup("toyota_rav4_tssp"), "arc_r500_25mps");
  EXPECT_GT(lka.summary.active_fraction, 0.99);
  // The same car on latctl's matrix: 0.042 m max, 0.010 m in the steady window. The torque path, limited to
  // 15 units per frame, keeps within 50 % of it.
  EXPECT_LT(lka.summary.max_abs_lateral_error_m, 1.5 * own.summary.max_abs_lateral_error_m);
  ASSERT_TRUE(lka.summary.steady_state_lateral_error_m.has_value());
  EXPECT_LT(*lka.summary.steady_state_lateral_error_m, 0.02);
  EXPECT_EQ(lka.summary.limit_violations, 0U);
  // Every frame of the car's matrix the simulated car sent passed the firmware's checks (Toyota's sums, periods,
  // ranges); the wheel speeds' mean is the speed; the angle went out as STEER_ANGLE (1.5 deg) + STEER_FRACTION (0.1
  // deg) and came back within 0.1 deg of what the EPS measured (the row's truth is sampled at the cycle, the frame up
  // to one 12 ms period before).
  EXPECT_EQ(lka.stats.ecu_rx.rejected, 0U);
  EXPECT_GT(lka.stats.ecu_rx.accepted, 10000U);
  for (std::size_t i = 100; i < lka.trace.size(); ++i) {
    const sim::TraceRow& r = lka.trace[i];
    EXPECT_NEAR(r.swa_meas_bus_deg, r.swa_meas_deg, 0.1 + 0.012 * std::fabs(r.swa_rate_deg_s)) << r.t_s;
    // The speed carries the motion sensor's white noise (0.02 m/s rms): within 5 sigma.
    EXPECT_NEAR(r.speed_bus_mps, r.speed_mps, 0.1) << r.t_s;
  }

  // The bus: STEERING_LKA (0x2E4) by hand against the motor torque STEER_TORQUE_SENSOR (0x260) reported before it.
  double meas = 0.0;
  int last = 0;
  std::size_t frames = 0;
  std::size_t requesting = 0;
  unsigned counter = 0;
  for (const latctl::hal::CanFrame& f : lka.bus_log) {
    if (f.id == 0x260 && f.bus == 0) meas = be16(f, 5) * 0.73;
    if (f.id != 0x2E4) continue;
    ASSERT_EQ(f.len, 5U);
    EXPECT_EQ(f.data[4], toyota_sum(f));
    if (frames > 0) {
      EXPECT_EQ((f.data[0] >> 1) & 0x3FU, (counter + 1) % 64);
    }
    counter = (f.data[0] >> 1) & 0x3FU;
    ++frames;
    const int t = be16(f, 1);
    if ((f.data[0] & 1U) == 0) {
      EXPECT_EQ(t, 0);
    } else {
      ++requesting;
      EXPECT_LE(std::abs(t), 1500);
      if (last >= 0) {
        EXPECT_LE(t, last + 15);
        EXPECT_GE(t, std::max(last - 25, -15));
      } else {
        EXPECT_GE(t, last - 15);
        EXPECT_LE(t, std::min(last + 25, 15));
      }
      const bool inside = t <= std::max(meas + 350, 350.0) && t >= std::min(meas - 350, -350.0);
      const bool coming_down = (t > 0 && t <= last - 25) || (t < 0 && t >= last + 25);
      EXPECT_TRUE(inside || coming_down) << t << " against " << meas;
    }
    last = t;
  }
  EXPECT_GT(frames, 2900U);  // 100 Hz over the 30 s run
  EXPECT_GT(requesting, 2900U);
}

TEST_F(PortSil, TheAnglePortHoldsTheArcWithinToyotasAngleRates) {
  const sim::RunResult own = run(setup(nullptr), "arc_r500_25mps");
  const sim::RunResult lta = run(setup("toyota_tss2"), "arc_r500_25mps");
  EXPECT_GT(lta.summary.active_fraction, 0.99);
  EXPECT_LT(lta.summary.max_abs_lateral_error_m, 1.5 * own.summary.max_abs_lateral_error_m);
  EXPECT_EQ(lta.summary.limit_violations, 0U);
  // STEERING_LTA (0x191) at 50 Hz; at 25 m/s Toyota allows 0.15 deg per frame growing, 0.26 otherwise.
  double last = 0.0;
  bool last_request = false;
  std::size_t frames = 0;
  for (const latctl::hal::CanFrame& f : lta.bus_log) {
    if (f.id != 0x191) continue;
    ASSERT_EQ(f.len, 8U);
    EXPECT_EQ(f.data[7], toyota_sum(f));
    const bool request = (f.data[0] & 1U) != 0;
    EXPECT_EQ(request, ((f.data[3] >> 1) & 1U) != 0);  // STEER_REQUEST_2
    const double a = be16(f, 1) * 0.0573;
    EXPECT_LE(std::fabs(a), 94.9461);
    if (request && last_request) {
      const bool growing = std::fabs(a) > std::fabs(last) && a * last >= 0.0;
      EXPECT_LE(std::fabs(a - last), (growing ? 0.15 : 0.26) + 1e-9) << frames;
    }
    last = a;
    last_request = request;
    ++frames;
  }
  EXPECT_GT(frames, 1450U);  // 50 Hz over 30 s
}

// The inner loop's tracking: a 5 deg steering-wheel step at 20 m/s on a straight, through the RAV4 port's torque
// loop (its gains and Toyota's limits, command units over the port's 1500) into the torque EPS, beside the angle
// servo's answer to the same step. The numbers are written as test properties for docs/ports.md.
struct Step {
  double rise_s = 0.0;     // 10 % to 90 %
  double overshoot = 0.0;  // peak / step - 1
  double settle_s = 0.0;   // last time outside +-5 %
};

Step step_response(bool torque) {
  const auto file = latctl::config::load_vehicle_file(latctl::test::vehicle_config("toyota_rav4_2018").string());
  plant::PlantParams pp = plant::plant_params(file);
  pp.steering.mode = torque ? plant::SteeringMode::kTorque : plant::SteeringMode::kAngle;
  plant::Scenario sc;
  sc.name = "step";
  sc.duration_s = 4.0;
  sc.segments = {{plant::SegmentKind::kStraight, 3000.0, 0.0, 0.0}};
  sc.speed = plant::SpeedProfile({0.0}, {20.0});
  plant::Plant p(file.vehicle, pp, sc, 1);
  const app::Port port =
      app::load_port_file((latctl::test::source_dir() / "firmware/config/ports/toyota_rav4_tssp.toml").string()).port;
  core::TorqueLoop loop;
  EXPECT_TRUE(loop.configure(port.tx_message.torque));
  const double ref_deg = 5.0;
  Step s;
  double t10 = -1.0;
  double t90 = -1.0;
  double peak = 0.0;
  for (int cycle = 1; cycle <= 400; ++cycle) {
    const double t = cycle * 0.01;
    p.advance_to(t);
    const plant::EpsSample* eps = nullptr;
    const std::vector<plant::SensorMessage> msgs = p.take_messages();
    for (const plant::SensorMessage& m : msgs) {
      if (const auto* e = std::get_if<plant::EpsSample>(&m)) eps = e;
    }
    EXPECT_NE(eps, nullptr);
    if (eps == nullptr) return s;
    if (torque) {
      core::TorqueLoopInput in;
      in.request = true;
      in.swa_cmd_deg = ref_deg;
      in.swa_meas_deg = eps->swa_rad * 180.0 / M_PI;
      in.swa_rate_meas_deg_s = eps->swa_rate_rad_s * 180.0 / M_PI;
      in.eps_torque_meas = eps->motor_torque_fraction * port.tx_message.torque.max;
      in.dt_s = 0.01;
      p.command_steering_torque(loop.step(in).command / port.tx_message.torque.max, true);
    } else {
      p.command_steering(ref_deg * M_PI / 180.0, true);
    }
    const double swa = p.truth().swa_rad * 180.0 / M_PI;
    if (t10 < 0.0 && swa >= 0.1 * ref_deg) t10 = t;
    if (t90 < 0.0 && swa >= 0.9 * ref_deg) t90 = t;
    peak = std::max(peak, swa);
    if (std::fabs(swa - ref_deg) > 0.05 * ref_deg) s.settle_s = t;
  }
  s.rise_s = t90 - t10;
  s.overshoot = peak / ref_deg - 1.0;
  return s;
}

TEST_F(PortSil, TheTorqueLoopTracksAStepOfTheAngleBesideTheAngleServo) {
  const Step servo = step_response(false);
  const Step torque = step_response(true);
  RecordProperty("servo_rise_s", std::to_string(servo.rise_s));
  RecordProperty("servo_overshoot", std::to_string(servo.overshoot));
  RecordProperty("servo_settle_s", std::to_string(servo.settle_s));
  RecordProperty("torque_rise_s", std::to_string(torque.rise_s));
  RecordProperty("torque_overshoot", std::to_string(torque.overshoot));
  RecordProperty("torque_settle_s", std::to_string(torque.settle_s));
  // The torque path is slower (Toyota's +15 units per frame, the motor's lag, the tyres' aligning torque), but it
  // gets there: within 1.5 s to 90 %, at most 25 % overshoot, within 5 % from 3 s on.
  EXPECT_GT(torque.rise_s, 0.0);
  EXPECT_LT(torque.rise_s, 1.5);
  EXPECT_LT(torque.overshoot, 0.25);
  EXPECT_LT(torque.settle_s, 3.0);
  EXPECT_LT(servo.rise_s, torque.rise_s);
}

}  // namespace
