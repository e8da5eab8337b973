// The whole cycle on the in-memory bus: a scripted car (hand-built frames) drives the real controller (Lincoln
// MKZ file, built-in gain table) to ACTIVE; what the firmware sends is decoded by hand and must agree with the
// controller's outputs and with the geometry the car set up.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "latctl/app/fw_cycle.hpp"
#include "latctl/builtin_gains/builtin_gains.hpp"
#include "latctl/config/vehicle_file.hpp"
#include "scripted_car.hpp"
#include "support/test_paths.hpp"

namespace app = latctl::app;
namespace hf = latctl::apptest;
using latctl::core::Mode;

namespace {

constexpr std::int64_t kPeriod = 10'000'000;

class CycleTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto file = latctl::config::load_vehicle_file(latctl::test::vehicle_config("lincoln_mkz").string());
    auto table = std::make_unique<latctl::core::GainTable>();
    ASSERT_EQ(latctl::builtin_gains::load(*table), latctl::core::GainTable::Status::kOk);
    fw = std::make_unique<app::FwCycle>();
    // The scripted car's lines stand still whatever the car steers: on dead reckoning the error is the frames'
    // geometry exactly, which is what these tests check the encoding against (the Kalman estimator's model would
    // see the car move and drift from them).
    latctl::core::ControllerParams params;
    params.estimator_kalman = false;
    const auto r = fw->configure(file.vehicle, params, *table);
    ASSERT_TRUE(r.ok()) << app::describe(r);
    endpoint = bus.connect("fw");
    ASSERT_TRUE(endpoint->open());
    ASSERT_TRUE(endpoint->activate());
    car = std::make_unique<hf::ScriptedCar>(bus);
    fw->start(clock.now_ns());
  }

  // One 10 ms tick: the car sends, the firmware cycles, the car reads.
  void tick() {
    car->send_tick(ticks);
    clock.advance_ns(1'000'000);  // frames are 1 ms old when the cycle runs
    fw->run(*endpoint, clock.now_ns(), {}, 0);
    car->collect();
    clock.advance_ns(kPeriod - 1'000'000);
    ++ticks;
  }

  latctl::hal::ManualClock clock{1'000'000'000};
  latctl::hal::MemoryBus bus{"test", clock};
  std::unique_ptr<latctl::hal::MemoryEndpoint> endpoint;
  std::unique_ptr<hf::ScriptedCar> car;
  std::unique_ptr<app::FwCycle> fw;
  std::uint64_t ticks = 0;
};

TEST_F(CycleTest, EngagesAndItsCommandsDecodeToTheControllersOutputs) {
  // Lines at +1.5 / -2.1 m (ISO, y left): the lane centre is at y = -0.3 m, so the car is 0.3 m LEFT of it.
  car->state.left_c0_m = 1.5;
  car->state.right_c0_m = -2.1;
  bool active = false;
  int checked = 0;
  int active_cycles = 0;
  double last_active_cmd = 0.0;
  std::uint8_t expected_counter = 0;
  for (int i = 0; i < 300; ++i) {
    car->clear_received();
    tick();
    const auto& out = fw->outputs();
    ASSERT_EQ(car->received().size(), 3U) << "one command, one status and one safety status per cycle";
    const auto& cmd_frame = car->received()[0];
    const auto& status_frame = car->received()[1];
    ASSERT_EQ(cmd_frame.id, 0x200U);
    ASSERT_EQ(status_frame.id, 0x210U);
    ASSERT_EQ(car->received()[2].id, 0x211U);
    const hf::Command cmd = hf::read_command(cmd_frame);
    const hf::Status st = hf::read_status(status_frame);
    EXPECT_TRUE(cmd.crc_ok);
    EXPECT_EQ(cmd.counter, expected_counter);
    expected_counter = static_cast<std::uint8_t>((expected_counter + 1) % 16);
    EXPECT_EQ(cmd.request, out.steer_request);
    EXPECT_NEAR(cmd.angle_deg, out.swa_cmd_deg, 0.05 + 1e-9);  // 0.1 deg resolution, rounded
    EXPECT_EQ(st.mode, static_cast<unsigned>(out.mode));
    EXPECT_EQ(st.fault_bits, out.fault_bits);
    if (out.mode == Mode::kActive) {
      active = true;
      ++active_cycles;
      last_active_cmd = cmd.angle_deg;
      EXPECT_TRUE(cmd.request);
      // e_d from the frame geometry alone: 0.3 m left of centre (1/256 m lane quantisation, 1 mm status field).
      EXPECT_NEAR(st.lateral_error_m, 0.3, 0.006);
      EXPECT_NEAR(st.lateral_error_m, out.diag.e_d_m, 0.0005 + 1e-9);
      ++checked;
    }
  }
  EXPECT_TRUE(active);
  EXPECT_GT(active_cycles, 100);
  // Left of centre: steer right (negative, ISO 8855), the measured angle having followed.
  EXPECT_LT(last_active_cmd, -0.05);
  EXPECT_EQ(fw->rx().frames_rejected(), 0U);
  EXPECT_EQ(fw->counters().cycles, 300U);
  EXPECT_GT(checked, 0);
  // The release frame: request bit off, next counter, angle kept.
  car->clear_received();
  fw->send_release(*endpoint, clock.now_ns());
  car->collect();
  ASSERT_EQ(car->received().size(), 1U);
  const hf::Command rel = hf::read_command(car->received()[0]);
  EXPECT_TRUE(rel.crc_ok);
  EXPECT_FALSE(rel.request);
  EXPECT_EQ(rel.counter, expected_counter);
  EXPECT_NEAR(rel.angle_deg, fw->outputs().swa_cmd_deg, 0.05 + 1e-9);
}

TEST_F(CycleTest, LosingVehicleDynamicsLeavesActive) {
  for (int i = 0; i < 100; ++i) tick();
  ASSERT_EQ(fw->outputs().mode, Mode::kActive);
  car->state.send_dynamics = false;
  // 50 ms timeout: a few cycles later the input is stale and the supervisor ramps out.
  for (int i = 0; i < 10; ++i) tick();
  EXPECT_EQ(fw->inputs().speed_health, latctl::core::Health::kStale);
  EXPECT_NE(fw->outputs().mode, Mode::kActive);
  EXPECT_EQ(fw->rx().stats(app::index_of(app::LatctlRx::kVehicleDynamics)).timeouts, 1U);
}

TEST_F(CycleTest, PersistentChecksumFailuresLatchFault) {
  for (int i = 0; i < 100; ++i) tick();
  ASSERT_EQ(fw->outputs().mode, Mode::kActive);
  car->state.corrupt_dynamics_crc = true;
  // Weight 3, threshold 10: the fourth bad frame in a row makes the failure persistent.
  for (int i = 0; i < 3; ++i) {
    tick();
    EXPECT_FALSE(fw->inputs().e2e.vehicle_dynamics);
  }
  tick();
  EXPECT_TRUE(fw->inputs().e2e.vehicle_dynamics);
  EXPECT_EQ(fw->outputs().mode, Mode::kFault);
  EXPECT_NE(fw->outputs().fault_bits & latctl::core::fault_bit::e2e_failure, 0U);
  EXPECT_FALSE(fw->outputs().steer_request);
  // Good frames again: the score drains and the flag clears, but FAULT stays latched (switch off and on).
  car->state.corrupt_dynamics_crc = false;
  for (int i = 0; i < 30; ++i) tick();
  EXPECT_FALSE(fw->inputs().e2e.vehicle_dynamics);
  EXPECT_EQ(fw->outputs().mode, Mode::kFault);
  EXPECT_EQ(fw->rx().total(app::RxResult::kBadChecksum), 4U);
}

TEST_F(CycleTest, SwitchOffMeansNoRequest) {
  car->state.lka_switch = false;
  for (int i = 0; i < 100; ++i) {
    tick();
    EXPECT_FALSE(fw->outputs().steer_request);
  }
  EXPECT_TRUE(fw->outputs().mode == Mode::kOff || fw->outputs().mode == Mode::kStandby);
}

TEST_F(CycleTest, AFloodIsReadWithinBoundsAndOnlyTheNewestFramesAreChecked) {
  // 600 foreign frames in one cycle: all read (up to 4 x 256), the newest 256 (the default limit) checked, the 344
  // oldest dropped and counted; nothing is left for the next cycle.
  for (int i = 0; i < 600; ++i) (void)car->endpoint().send(hf::base(0x7FF, 8, 0));
  fw->run(*endpoint, clock.now_ns(), {}, 0);
  EXPECT_EQ(fw->counters().frames_drained, 600U);
  EXPECT_EQ(fw->rx().frames_checked(), 256U);
  EXPECT_EQ(fw->counters().frames_dropped_backlog, 344U);
  EXPECT_EQ(fw->counters().cycles_with_backlog, 1U);
  clock.advance_ns(kPeriod);
  fw->run(*endpoint, clock.now_ns(), {}, 0);
  EXPECT_EQ(fw->counters().frames_drained, 600U);
  EXPECT_EQ(fw->counters().cycles_with_backlog, 1U);
  EXPECT_EQ(fw->counters().cycles, 2U);
}

// 1000 foreign frames per cycle for 1 s while the car keeps sending: the loop checks 256 per cycle and the backlog
// never grows; one cycle after the flood stops every frame is the car's again and the signals are fresh.
TEST_F(CycleTest, TheLoopRecoversWithinACycleAfterAFlood) {
  car->state.left_c0_m = 1.5;
  car->state.right_c0_m = -2.1;
  for (int i = 0; i < 100; ++i) {
    for (int j = 0; j < 1000; ++j) (void)car->endpoint().send(hf::base(0x7FF, 8, 0));
    tick();
  }
  EXPECT_EQ(fw->counters().cycles_with_backlog, 100U);
  const std::uint64_t drained = fw->counters().frames_drained;
  tick();
  // The cycle after the flood read only the car's frames of this tick (7) and left nothing behind.
  EXPECT_LE(fw->counters().frames_drained - drained, 10U);
  EXPECT_EQ(fw->counters().cycles_with_backlog, 100U);
  tick();
  EXPECT_EQ(fw->inputs().speed_health, latctl::core::Health::kFresh);
  EXPECT_EQ(fw->inputs().eps_health, latctl::core::Health::kFresh);
}

TEST_F(CycleTest, FramesStampedInTheFutureAreTakenAsReceivedNow) {
  car->send_tick(0);
  clock.advance_ns(1'000'000);
  // An offset that puts the bus clock 10 ms behind the loop clock: every frame, 1 ms old, looks 9 ms early.
  fw->run(*endpoint, clock.now_ns(), {}, -10'000'000);
  EXPECT_GT(fw->counters().frames_future_stamped, 0U);
  EXPECT_EQ(fw->inputs().speed_health, latctl::core::Health::kFresh);
}

TEST_F(CycleTest, StatusCarriesLoopOverrunsAndWorstWakeUpLatency) {
  car->send_tick(0);
  fw->run(*endpoint, clock.now_ns(), {300, 1'234'567}, 0);
  car->collect();
  ASSERT_EQ(car->received().size(), 3U);
  const hf::Status st = hf::read_status(car->received()[1]);
  EXPECT_EQ(st.overruns, 255U);                     // saturates
  EXPECT_NEAR(st.wakeup_latency_us, 1230.0, 1e-9);  // 1234.567 us at 10 us resolution
}

// Another node sends on our STEERING_COMMAND id (request on, +100 deg): panda's relay malfunction. The firmware
// goes to FAULT in the same cycle, releases, and stays there: the switch going off and on does not clear it.
TEST_F(CycleTest, OurOwnCommandIdFromTheBusLatchesFault) {
  car->state.left_c0_m = 1.5;
  car->state.right_c0_m = -2.1;
  for (int i = 0; i < 100 && fw->outputs().mode != Mode::kActive; ++i) tick();
  ASSERT_EQ(fw->outputs().mode, Mode::kActive);
  latctl::hal::CanFrame foreign = hf::base(0x200, 4, clock.now_ns());
  foreign.data = {0x00, 0x10, 0xE8, 0x03};
  ASSERT_EQ(car->endpoint().send(foreign), latctl::hal::SendResult::kSent);
  car->clear_received();
  tick();
  EXPECT_EQ(fw->outputs().mode, Mode::kFault);
  ASSERT_EQ(car->received().size(), 3U);
  EXPECT_FALSE(hf::read_command(car->received()[0]).request);
  EXPECT_TRUE(fw->rx().relay_malfunction());
  // LATCTL_SAFETY bit 21: RELAY_MALFUNCTION.
  EXPECT_EQ((car->received()[2].data[2] >> 5) & 1U, 1U);
  car->state.lka_switch = false;
  for (int i = 0; i < 30; ++i) tick();
  car->state.lka_switch = true;
  for (int i = 0; i < 100; ++i) {
    tick();
    ASSERT_EQ(fw->outputs().mode, Mode::kFault) << i;
  }
}

}  // namespace
