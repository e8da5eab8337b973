// Every controller of the suite runs through the firmware's own cycle (app::FwCycle -> core::Controller): the
// baselines differ from lqr only in the core::LateralLaw the controller calls. Shown here by what the copy of the
// pipeline the baselines once had did not do: the controller's configuration checks (an oversteering vehicle is
// refused for every law) and the cycle's per-cycle RX frame limit with its backlog counter.
#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>

#include "latctl/app/fw_cycle.hpp"
#include "latctl/config/vehicle_file.hpp"
#include "latctl/hal/clock.hpp"
#include "latctl/hal/memory_bus.hpp"
#include "latctl/lqr/lqr.hpp"
#include "latctl/sim/ecu.hpp"
#include "latctl/sim/vehicle_frames.hpp"
#include "support/test_paths.hpp"

namespace latctl::sim {
namespace {

struct Vehicle {
  config::VehicleFile file = config::load_vehicle_file(test::vehicle_config("lincoln_mkz").string());
  core::GainTable table;
  Vehicle() { lqr::fill_table(lqr::generate_gain_grid(file.vehicle, file.lqr), table); }
};

const Vehicle& setup() {
  static const Vehicle s;
  return s;
}

std::unique_ptr<BaselineLaw> stanley(const core::VehicleParams& v) {
  return std::make_unique<StanleyLaw>(v, StanleyParams{});
}

TEST(SimEcu, ABaselineIsTheFirmwareCycleWithItsLaw) {
  const Vehicle& s = setup();
  auto law = std::make_unique<PurePursuitLaw>(s.file.vehicle, PurePursuitParams{});
  const PurePursuitLaw* raw = law.get();
  const Ecu ecu(s.file.vehicle, s.file.controller, std::move(law));
  EXPECT_EQ(ecu.law(), raw);
  EXPECT_EQ(&ecu.firmware().controller().law(), raw);
  const Ecu lqr(s.file.vehicle, s.file.controller, s.table);
  EXPECT_EQ(lqr.law(), nullptr);
  EXPECT_NE(dynamic_cast<const core::LqrLaw*>(&lqr.firmware().controller().law()), nullptr);
}

TEST(SimEcu, AnOversteeringVehicleIsRefusedForEveryController) {
  const Vehicle& s = setup();
  core::VehicleParams v = s.file.vehicle;
  v.cr_axle_n_per_rad = 40000.0;  // L + Kv v^2 < L/4 below 40 m/s
  EXPECT_THROW(Ecu(v, s.file.controller, s.table), std::runtime_error);
  EXPECT_THROW(Ecu(v, s.file.controller, stanley(v)), std::runtime_error);
  EXPECT_THROW(Ecu(v, s.file.controller, std::make_unique<PurePursuitLaw>(v, PurePursuitParams{})), std::runtime_error);
  ApolloParams ap;
  ap.lqr = s.file.lqr;
  try {
    const Ecu e(v, s.file.controller, std::make_unique<ApolloLaw>(v, ap));
    FAIL() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("oversteers"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("apollo"), std::string::npos) << e.what();
  }
}

TEST(SimEcu, ABaselineChecksAtMostTheCyclesFrameLimitAndCountsWhatItDrops) {
  const Vehicle& s = setup();
  hal::ManualClock clock(0);
  hal::MemoryBus bus("sim", clock);
  auto vehicle = bus.connect("vehicle");
  auto ecu_node = bus.connect("ecu");
  ASSERT_TRUE(vehicle->open() && vehicle->activate() && ecu_node->open() && ecu_node->activate());
  Ecu ecu(s.file.vehicle, s.file.controller, stanley(s.file.vehicle));
  const std::size_t limit = app::FwCycleParams{}.max_rx_frames_per_cycle;
  hal::CanFrame foreign{};
  foreign.id = 0x7F0;  // not a controller input
  foreign.len = 8;
  for (std::size_t i = 0; i < limit + 44; ++i) ASSERT_EQ(vehicle->send(foreign), hal::SendResult::kSent);
  // All read in one cycle (up to 4 x the limit), the newest `limit` checked, the 44 oldest dropped and counted.
  ecu.cycle(*ecu_node, 10'000'000);
  EXPECT_EQ(ecu.firmware().counters().frames_drained, limit + 44);
  EXPECT_EQ(ecu.firmware().counters().frames_dropped_backlog, 44u);
  EXPECT_EQ(ecu.rx_counters().cycles_with_backlog, 1u);
  ecu.cycle(*ecu_node, 20'000'000);
  EXPECT_EQ(ecu.firmware().counters().frames_drained, limit + 44);
  EXPECT_EQ(ecu.rx_counters().cycles_with_backlog, 1u);
  EXPECT_EQ(ecu.rx_counters().ignored, limit);
}

// The producers agree on the lane frame's time: the plant exposes at t and publishes at t + latency, the vehicle
// side puts the frames on the bus at the publish time, and the controller's Inputs carry that arrival (the
// controller alone dates it back by camera_latency_s).
TEST(SimEcu, ALaneFrameReachesTheControllerStampedWithItsArrival) {
  const Vehicle& s = setup();
  hal::ManualClock clock(0);
  hal::MemoryBus bus("sim", clock);
  auto vehicle = bus.connect("vehicle");
  auto ecu_node = bus.connect("ecu");
  ASSERT_TRUE(vehicle->open() && vehicle->activate() && ecu_node->open() && ecu_node->activate());
  Ecu ecu(s.file.vehicle, s.file.controller, s.table);
  plant::CameraFrame c;
  c.exposure_time_s = 2.0;
  c.publish_time_s = 2.0 + s.file.controller.camera_latency_s;
  c.left = {1.75, 0.0, 0.0, 0.0, 3, 60.0};
  c.right = {-1.75, 0.0, 0.0, 0.0, 3, 60.0};
  VehicleFrameEncoder enc;
  std::vector<hal::CanFrame> frames;
  enc.encode(c, frames);
  for (const hal::CanFrame& f : frames) {
    clock.set_ns(f.timestamp_ns);
    ASSERT_EQ(vehicle->send(f), hal::SendResult::kSent);
  }
  ecu.cycle(*ecu_node, 2'070'000'000);
  EXPECT_NEAR(ecu.firmware().inputs().left_lane.arrival_time_s, c.publish_time_s, 1e-9);
  EXPECT_NEAR(ecu.firmware().inputs().right_lane.arrival_time_s, c.publish_time_s, 1e-9);
}

}  // namespace
}  // namespace latctl::sim
