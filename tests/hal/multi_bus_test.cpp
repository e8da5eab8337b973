// MultiBus: two in-memory buses as one node's two buses. Frames come back tagged with the bus they arrived on and
// go out on the bus they name; the lifecycle reaches every member; health is the worst member's with the counters
// summed once; a member that cannot open leaves none open.
#include <gtest/gtest.h>

#include <array>
#include <memory>
#include <vector>

#include "latctl/hal/candump_bus.hpp"
#include "latctl/hal/memory_bus.hpp"
#include "latctl/hal/multi_bus.hpp"

namespace latctl::hal {
namespace {

CanFrame frame(std::uint32_t id, std::int64_t t_ns) {
  CanFrame f;
  f.id = id;
  f.len = 1;
  f.data[0] = static_cast<std::uint8_t>(id);
  f.timestamp_ns = t_ns;
  return f;
}

struct TwoBuses {
  ManualClock clock{0};
  MemoryBus pt{"pt", clock};
  MemoryBus camera{"camera", clock};
  std::unique_ptr<MemoryEndpoint> car_pt = pt.connect("car");
  std::unique_ptr<MemoryEndpoint> car_camera = camera.connect("camera");
  std::unique_ptr<MultiBus> node;
  TwoBuses() {
    std::vector<std::unique_ptr<CanBus>> members;
    members.push_back(pt.connect("ecu"));
    members.push_back(camera.connect("ecu"));
    node = std::make_unique<MultiBus>("pt+camera", std::move(members));
    EXPECT_TRUE(car_pt->open() && car_pt->activate());
    EXPECT_TRUE(car_camera->open() && car_camera->activate());
  }
};

TEST(MultiBus, FramesCarryTheIndexOfTheBusTheyCameOn) {
  TwoBuses b;
  ASSERT_TRUE(b.node->open());
  ASSERT_TRUE(b.node->activate());
  ASSERT_EQ(b.car_pt->send(frame(0x100, 1)), SendResult::kSent);
  ASSERT_EQ(b.car_camera->send(frame(0x766, 2)), SendResult::kSent);
  ASSERT_EQ(b.car_pt->send(frame(0x101, 3)), SendResult::kSent);
  std::array<CanFrame, 8> out{};
  const std::size_t n = b.node->receive(out);
  ASSERT_EQ(n, 3U);
  std::size_t on_pt = 0;
  std::size_t on_camera = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (out[i].id == 0x766) {
      EXPECT_EQ(out[i].bus, 1U);
      ++on_camera;
    } else {
      EXPECT_EQ(out[i].bus, 0U);
      ++on_pt;
    }
  }
  EXPECT_EQ(on_pt, 2U);
  EXPECT_EQ(on_camera, 1U);
  EXPECT_EQ(b.node->health().counters.rx_frames, 3U);  // counted once, not by the member and again here
}

TEST(MultiBus, AFrameGoesOutOnTheBusItNames) {
  TwoBuses b;
  ASSERT_TRUE(b.node->open());
  CanFrame f = frame(0x2E4, 5);
  EXPECT_EQ(b.node->send(f), SendResult::kNotActive);  // not yet active: nothing leaves
  EXPECT_EQ(b.node->health().counters.tx_refused, 1U);
  ASSERT_TRUE(b.node->activate());
  ASSERT_EQ(b.node->send(f), SendResult::kSent);
  f.bus = 1;
  f.id = 0x2E5;
  ASSERT_EQ(b.node->send(f), SendResult::kSent);
  f.bus = 2;
  EXPECT_EQ(b.node->send(f), SendResult::kInvalid);  // no third bus
  std::array<CanFrame, 4> got{};
  ASSERT_EQ(b.car_pt->receive(got), 1U);
  EXPECT_EQ(got[0].id, 0x2E4U);
  ASSERT_EQ(b.car_camera->receive(got), 1U);
  EXPECT_EQ(got[0].id, 0x2E5U);
  EXPECT_EQ(got[0].bus, 0U);  // on its own bus, it is that bus's frame
  EXPECT_EQ(b.node->health().counters.tx_frames, 2U);
  EXPECT_EQ(b.node->health().counters.tx_refused, 1U);
}

TEST(MultiBus, NoBusStarvesTheOther) {
  TwoBuses b;
  ASSERT_TRUE(b.node->open());
  for (int i = 0; i < 6; ++i) ASSERT_EQ(b.car_pt->send(frame(0x100, i)), SendResult::kSent);
  for (int i = 0; i < 6; ++i) ASSERT_EQ(b.car_camera->send(frame(0x766, i)), SendResult::kSent);
  // Reads of 4: the bus read first takes turns, so both buses are served by the second read.
  std::array<CanFrame, 4> out{};
  std::size_t camera = 0;
  for (int r = 0; r < 2; ++r) {
    ASSERT_EQ(b.node->receive(out), 4U);
    for (const CanFrame& f : out) camera += f.bus == 1 ? 1 : 0;
  }
  EXPECT_GT(camera, 0U);
  EXPECT_LT(camera, 8U);
}

TEST(MultiBus, AMemberThatCannotOpenLeavesNoneOpen) {
  ManualClock clock(0);
  MemoryBus pt("pt", clock);
  std::vector<std::unique_ptr<CanBus>> members;
  members.push_back(pt.connect("ecu"));
  CandumpBusOptions missing;
  missing.path = "/nonexistent/latctl-multi-bus-test.log";
  missing.clock = &clock;
  members.push_back(std::make_unique<CandumpBus>(missing));
  MultiBus node("pt+missing", std::move(members));
  EXPECT_FALSE(node.open());
  EXPECT_EQ(node.lifecycle(), Lifecycle::kUnconfigured);
  EXPECT_EQ(node.member(0).lifecycle(), Lifecycle::kUnconfigured);
  EXPECT_NE(node.status_message().find("bus 1"), std::string::npos) << node.status_message();
  EXPECT_FALSE(node.health().can_transmit());
}

TEST(MultiBus, MembersOnDifferentClocksAreRefused) {
  ManualClock clock(0);
  MemoryBus pt("pt", clock);
  std::vector<std::unique_ptr<CanBus>> members;
  members.push_back(pt.connect("ecu"));
  members.push_back(std::make_unique<NullBus>());  // monotonic, the memory bus simulated
  MultiBus node("mixed", std::move(members));
  EXPECT_FALSE(node.open());
  EXPECT_NE(node.status_message().find("another clock"), std::string::npos) << node.status_message();
}

TEST(MultiBus, RefusesNoMembers) { EXPECT_THROW(MultiBus("none", {}), std::invalid_argument); }

}  // namespace
}  // namespace latctl::hal
