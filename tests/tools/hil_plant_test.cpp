// The HIL plant's loop (tools/hil) on a scripted bus: the start-up rule (nothing runs and nothing is sent until the
// controller's LATCTL_STATUS is seen; what came before is not part of the run), the scenario grid (one row per
// 10 ms from t = 0), the frames it sends (exactly those the SIL vehicle encoder makes from the same plant, byte for
// byte, in order), and a command acting from the instant the bus stamped it (the trace's truth equals an offline
// plant commanded at that instant). The same on a car port (the RAV4's STEERING_LKA torque port, with opendbc's DBC
// from the shared CAN data): the car's command message starts the run, the frames are those of the SIL car side
// (sim::PortVehicle) with their bus indices, and a torque command steers the torque EPS from its stamp. The loop
// runs in real time for a fraction of a second; nothing here depends on how late it wakes up.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <span>
#include <sstream>
#include <vector>

#include "latctl/core/types.hpp"
#include "latctl/dbc/codec.hpp"
#include "latctl/dbc/e2e.hpp"
#include "latctl/dbc/latctl_messages.hpp"
#include "latctl/hal/can_bus.hpp"
#include "latctl/hal/clock.hpp"
#include "latctl/hil/realtime_plant.hpp"
#include "latctl/plant/plant.hpp"
#include "latctl/plant/scenario.hpp"
#include "latctl/sim/port_vehicle.hpp"
#include "latctl/sim/sim_run.hpp"
#include "latctl/sim/vehicle_frames.hpp"
#include "support/scratch.hpp"
#include "support/test_paths.hpp"

namespace latctl::hil {
namespace {

namespace msg = dbc::latctl_if;

// A bus whose receive side is a script: on its Nth receive() call it hands out the frames queued for that call,
// stamped then on CLOCK_MONOTONIC. Everything sent is kept.
class ScriptedBus final : public hal::CanBus {
 public:
  ScriptedBus() : CanBus("scripted") {}
  struct Due {
    std::uint64_t call = 0;
    hal::CanFrame frame;
  };
  std::vector<Due> script;
  std::vector<hal::CanFrame> sent;
  std::vector<std::int64_t> handed_out_ns;  // the stamp given to each scripted frame, in order
  std::uint64_t calls = 0;

  [[nodiscard]] hal::TimestampClock timestamp_clock() const noexcept override {
    return hal::TimestampClock::kMonotonic;
  }

 protected:
  bool do_open() override { return true; }
  void do_close() noexcept override {}
  std::size_t do_receive(std::span<hal::CanFrame> out) noexcept override {
    ++calls;
    std::size_t n = 0;
    for (const Due& d : script) {
      if (d.call != calls || n == out.size()) continue;
      out[n] = d.frame;
      out[n].timestamp_ns = hal::monotonic_now_ns();
      handed_out_ns.push_back(out[n].timestamp_ns);
      ++n;
    }
    return n;
  }
  hal::SendResult do_send(const hal::CanFrame& f) noexcept override {
    sent.push_back(f);
    return hal::SendResult::kSent;
  }
};

hal::CanFrame status_frame() {
  msg::LatctlStatus s;
  s.mode = msg::LatctlStatus::Mode::kStandby;
  hal::CanFrame f;
  f.id = msg::LatctlStatus::kId;
  f.len = msg::LatctlStatus::kLength;
  EXPECT_TRUE(msg::encode(s, std::span<std::uint8_t>(f.data.data(), f.len)).ok());
  return f;
}

hal::CanFrame command_frame(double swa_deg, std::uint8_t counter) {
  msg::SteeringCommand c;
  c.steer_request = true;
  c.steer_angle_cmd_deg = swa_deg;
  hal::CanFrame f;
  f.id = msg::SteeringCommand::kId;
  f.len = msg::SteeringCommand::kLength;
  EXPECT_TRUE(msg::encode(c, counter, std::span<std::uint8_t>(f.data.data(), f.len)).ok());
  return f;
}

// The trace of a run in which one command arrived at ta: row by row the truth of `p` stepped on the same 10 ms grid
// and commanded by `command` at ta (the wheel angle and the lateral position exact), the request bit set from then on.
template <typename Command>
void expect_trace_of_plant_commanded_at(const std::vector<sim::TraceRow>& trace, plant::Plant& p, double ta,
                                        Command command) {
  bool commanded = false;
  for (std::size_t k = 0; k < trace.size(); ++k) {
    const double t = static_cast<double>(k) * 0.01;
    if (!commanded && ta <= t) {
      p.advance_to(ta);
      command(p);
      commanded = true;
    }
    p.advance_to(t);
    const plant::Truth truth = p.truth();
    EXPECT_DOUBLE_EQ(trace[k].swa_meas_deg, truth.swa_rad * core::kDegPerRad) << "t = " << t;
    EXPECT_DOUBLE_EQ(trace[k].y_m, truth.state.y_m) << "t = " << t;
    EXPECT_EQ(trace[k].steer_request, commanded) << "t = " << t;
  }
  EXPECT_TRUE(commanded);
}

struct Fixture {
  sim::SimSetup setup = sim::load_sim_setup(test::vehicle_config("lincoln_mkz").string());
  plant::Scenario scenario = plant::load_scenario_file(plant::resolve_scenario("offset_left_20mps"));
};

TEST(RealtimePlant, WithoutAControllerNothingRunsAndNothingIsSent) {
  Fixture fx;
  ScriptedBus bus;
  ASSERT_TRUE(bus.open() && bus.activate());
  RealtimePlantOptions o;
  o.wait_controller_s = 0.05;
  o.duration_s = 0.1;
  std::ostringstream log;
  const RealtimePlantResult r = run_realtime_plant(fx.setup, fx.scenario, bus, o, nullptr, log);
  EXPECT_TRUE(r.controller_missing);
  EXPECT_TRUE(r.run.trace.empty());
  EXPECT_TRUE(bus.sent.empty());
  EXPECT_EQ(r.stats.start_monotonic_ns, 0);
}

TEST(RealtimePlant, StartsOnTheControllersStatusAndSendsWhatTheSilVehicleSends) {
  Fixture fx;
  ScriptedBus bus;
  bus.script.push_back({3, status_frame()});          // the controller appears on the third poll
  bus.script.push_back({3, command_frame(12.0, 0)});  // said before t = 0: not part of the run
  ASSERT_TRUE(bus.open() && bus.activate());
  RealtimePlantOptions o;
  o.duration_s = 0.2;
  std::ostringstream log;
  const RealtimePlantResult r = run_realtime_plant(fx.setup, fx.scenario, bus, o, nullptr, log);
  ASSERT_FALSE(r.controller_missing);
  EXPECT_FALSE(r.stats.stopped_early);
  EXPECT_EQ(r.stats.frames_discarded_at_start, 2u);
  EXPECT_EQ(r.stats.controller_frames.commands, 0u);  // the pre-start command was never decoded as part of the run
  ASSERT_EQ(r.run.trace.size(), 21u);                 // t = 0, 0.01, ..., 0.2
  for (std::size_t k = 0; k < r.run.trace.size(); ++k) {
    EXPECT_DOUBLE_EQ(r.run.trace[k].t_s, static_cast<double>(k) * 0.01);
    EXPECT_FALSE(r.run.trace[k].steer_request);
  }

  // The SIL vehicle side, by hand: the same plant and encoder stepped to the same grid.
  plant::Plant p(fx.setup.vehicle, fx.setup.plant, fx.scenario, fx.scenario.seed);
  sim::VehicleFrameEncoder enc;
  std::vector<hal::CanFrame> want;
  for (int k = 0; k <= 20; ++k) {
    p.advance_to(k * 0.01);
    for (const plant::SensorMessage& m : p.take_messages()) enc.encode(m, want);
  }
  ASSERT_EQ(bus.sent.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(bus.sent[i].id, want[i].id) << "frame " << i;
    ASSERT_EQ(bus.sent[i].len, want[i].len) << "frame " << i;
    for (std::size_t b = 0; b < want[i].len; ++b) EXPECT_EQ(bus.sent[i].data[b], want[i].data[b]) << "frame " << i;
  }
  EXPECT_EQ(r.stats.frames_sent, want.size());
}

TEST(RealtimePlant, ACommandActsFromTheInstantTheBusStampedIt) {
  Fixture fx;
  ScriptedBus bus;
  bus.script.push_back({1, status_frame()});
  // Call 1 is the start-up poll, 2 the drain before t = 0, 3.. one per tick: this arrives during the run.
  bus.script.push_back({8, command_frame(-15.0, 1)});
  ASSERT_TRUE(bus.open() && bus.activate());
  RealtimePlantOptions o;
  o.duration_s = 0.3;
  std::ostringstream log;
  const RealtimePlantResult r = run_realtime_plant(fx.setup, fx.scenario, bus, o, nullptr, log);
  ASSERT_FALSE(r.controller_missing);
  ASSERT_EQ(bus.handed_out_ns.size(), 2u);
  EXPECT_EQ(r.stats.controller_frames.commands, 1u);
  EXPECT_EQ(r.stats.commands_applied, 1u);
  const double ta = static_cast<double>(bus.handed_out_ns[1] - r.stats.start_monotonic_ns) * 1e-9;
  ASSERT_GT(ta, 0.0);
  ASSERT_LT(ta, 0.25);

  // Offline: the same plant commanded at ta; the trace's truth must be this plant's at every row.
  plant::Plant p(fx.setup.vehicle, fx.setup.plant, fx.scenario, fx.scenario.seed);
  ASSERT_EQ(r.run.trace.size(), 31u);
  expect_trace_of_plant_commanded_at(r.run.trace, p, ta,
                                     [](plant::Plant& q) { q.command_steering(-15.0 * core::kRadPerDeg, true); });
  for (const sim::TraceRow& row : r.run.trace) EXPECT_DOUBLE_EQ(row.swa_cmd_deg, row.steer_request ? -15.0 : 0.0);
  // And the wheel did move towards the command (the EPS follows after its transport delay).
  EXPECT_LT(r.run.trace.back().swa_meas_deg, -1.0);
}

// ---- On a car port ----

class RealtimePlantPort : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto data = test::can_data_dir();
    if (!data) GTEST_SKIP() << test::can_data_missing_message();
    ASSERT_EQ(::setenv("LATCTL_DBC_PATH", (*data / "opendbc").c_str(), 1), 0);
    setup = sim::load_sim_setup(test::vehicle_config("toyota_rav4_2018").string());
    (void)sim::attach_car_port(setup, (test::source_dir() / "firmware/config/ports/toyota_rav4_tssp.toml").string());
  }
  // The car's command message (STEERING_LKA) as the firmware would send it: request bit, torque, Toyota's sum.
  [[nodiscard]] hal::CanFrame lka(bool request, double torque, std::uint8_t counter) const {
    const app::PortTx& tx = setup.port->tx_message;
    const dbc::MessageDesc& d = tx.message.desc;
    hal::CanFrame f;
    f.id = d.id;
    f.len = d.length;
    const std::span<std::uint8_t> payload(f.data.data(), d.length);
    EXPECT_TRUE(dbc::encode_signal(d.signals[tx.request[0]], request ? 1.0 : 0.0, payload).ok());
    EXPECT_TRUE(dbc::encode_signal(d.signals[tx.command], torque, payload).ok());
    EXPECT_TRUE(dbc::fill_e2e(d.e2e, d.id, counter, payload));
    return f;
  }
  sim::SimSetup setup;
  plant::Scenario scenario = plant::load_scenario_file(plant::resolve_scenario("offset_left_20mps"));
};

TEST_F(RealtimePlantPort, StartsOnTheCarsCommandMessageAndSendsWhatTheSilCarSends) {
  ScriptedBus bus;
  bus.script.push_back({1, status_frame()});      // latctl's status is no sign of life on a car's bus
  bus.script.push_back({3, lka(false, 0.0, 0)});  // the car's command message is
  ASSERT_TRUE(bus.open() && bus.activate());
  RealtimePlantOptions o;
  o.duration_s = 0.2;
  std::ostringstream log;
  const RealtimePlantResult r = run_realtime_plant(setup, scenario, bus, o, nullptr, log);
  ASSERT_FALSE(r.controller_missing);
  EXPECT_FALSE(r.stats.controller_seen_before_start);  // not on the first poll, where only the status was
  EXPECT_EQ(r.stats.frames_discarded_at_start, 2u);
  ASSERT_EQ(r.run.trace.size(), 21u);

  // The SIL car side, by hand: the same plant (its torque EPS) and sim::PortVehicle on the same grid.
  plant::Plant p(setup.vehicle, sim::plant_params_for(setup), scenario, scenario.seed);
  EXPECT_EQ(sim::plant_params_for(setup).steering.mode, plant::SteeringMode::kTorque);
  sim::PortVehicle car(*setup.port);
  std::vector<hal::CanFrame> want;
  for (int k = 0; k <= 20; ++k) {
    p.advance_to(k * 0.01);
    for (const plant::SensorMessage& m : p.take_messages()) {
      car.publish_due(std::llround(plant::publish_time_s(m) * 1e9) - 1, want);
      car.take(m, want);
    }
    car.publish_due(static_cast<std::int64_t>(k) * 10'000'000, want);
  }
  ASSERT_GT(want.size(), 40u);
  bool lanes_on_camera_bus = false;
  ASSERT_EQ(bus.sent.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(bus.sent[i].id, want[i].id) << "frame " << i;
    EXPECT_EQ(bus.sent[i].bus, want[i].bus) << "frame " << i;
    lanes_on_camera_bus = lanes_on_camera_bus || bus.sent[i].bus == 1;
    ASSERT_EQ(bus.sent[i].len, want[i].len) << "frame " << i;
    for (std::size_t b = 0; b < want[i].len; ++b) EXPECT_EQ(bus.sent[i].data[b], want[i].data[b]) << "frame " << i;
  }
  EXPECT_TRUE(lanes_on_camera_bus);  // the camera's lane frames go to the port's second bus
  EXPECT_EQ(r.stats.frames_sent, want.size());
  for (const sim::TraceRow& row : r.run.trace) {
    EXPECT_FALSE(row.steer_request);
    EXPECT_TRUE(std::isnan(row.swa_cmd_deg));  // the wire carries a torque
  }
}

TEST_F(RealtimePlantPort, ATorqueCommandSteersTheTorqueEpsFromTheInstantTheBusStampedIt) {
  ScriptedBus bus;
  bus.script.push_back({1, lka(false, 0.0, 0)});
  bus.script.push_back({8, lka(true, 600.0, 1)});  // during the run: 600 of 1500 units
  hal::CanFrame corrupt = lka(true, -1500.0, 2);
  corrupt.data[1] ^= 0x01;  // the sum no longer holds: the EPS ignores it
  bus.script.push_back({12, corrupt});
  ASSERT_TRUE(bus.open() && bus.activate());
  RealtimePlantOptions o;
  o.duration_s = 0.3;
  std::ostringstream log;
  const RealtimePlantResult r = run_realtime_plant(setup, scenario, bus, o, nullptr, log);
  ASSERT_FALSE(r.controller_missing);
  ASSERT_EQ(bus.handed_out_ns.size(), 3u);
  EXPECT_EQ(r.stats.controller_frames.commands, 1u);
  EXPECT_EQ(r.stats.controller_frames.bad_checksum, 1u);
  EXPECT_EQ(r.stats.commands_applied, 1u);
  const double ta = static_cast<double>(bus.handed_out_ns[1] - r.stats.start_monotonic_ns) * 1e-9;
  ASSERT_GT(ta, 0.0);
  ASSERT_LT(ta, 0.25);

  plant::Plant p(setup.vehicle, sim::plant_params_for(setup), scenario, scenario.seed);
  ASSERT_EQ(r.run.trace.size(), 31u);
  expect_trace_of_plant_commanded_at(r.run.trace, p, ta,
                                     [](plant::Plant& q) { q.command_steering_torque(600.0 / 1500.0, true); });
  // A positive torque turns the wheel left (ISO 8855: positive angle).
  EXPECT_GT(r.run.trace.back().swa_meas_deg, r.run.trace.front().swa_meas_deg + 0.5);
}

// The command line: a car port takes a bus spec for each of its buses, by name; a missing one, an unknown name or
// several specs without a port are refused before any bus is opened (exit 2); on buses where no controller talks
// the run does not start and says which message it waited for (exit 1).
TEST_F(RealtimePlantPort, TheCommandLineTakesABusPerPortBusAndNamesWhatItWaitedFor) {
  const test::ScratchDir dir;
  const std::string port = (test::source_dir() / "firmware/config/ports/toyota_rav4_tssp.toml").string();
  const std::string base = test::program("latctl") + " plant --vehicle " +
                           test::vehicle_config("toyota_rav4_2018").string() + " --scenario offset_left_20mps --out " +
                           (dir / "out").string();
  auto r = test::run_command(base + " --port " + port + " --bus pt=null");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no spec for the port's bus 'camera'"), std::string::npos) << r.output;
  r = test::run_command(base + " --port " + port + " --bus pt=null --bus radar=null");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("'radar' is not a bus of the port 'toyota_rav4_tssp'"), std::string::npos) << r.output;
  r = test::run_command(base + " --bus null --bus null");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("several --bus need --port"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "summary.json"));

  r = test::run_command(base + " --port " + port + " --bus pt=null --bus camera=null --wait-controller 0.2");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("no STEERING_LKA from a controller on pt=null camera=null"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace latctl::hil
