// The cycle function allocates nothing after start-up: malloc/calloc/realloc and every operator new are counted
// (tests/support/alloc_counter.cpp replaces them; under AddressSanitizer its allocator hooks count instead), around 10
// 000 full cycles on the memory bus with real traffic, rejections, timeouts, engage and ramp-out included.
#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>

#include "latctl/app/fw_cycle.hpp"
#include "latctl/builtin_gains/builtin_gains.hpp"
#include "latctl/config/vehicle_file.hpp"
#include "scripted_car.hpp"
#include "support/test_paths.hpp"

#include "support/alloc_counter.hpp"

namespace {
long allocations_so_far() { return static_cast<long>(latctl::test::allocation_count()); }
}  // namespace

namespace app = latctl::app;
namespace hf = latctl::apptest;

namespace {

TEST(CycleAllocations, CounterSeesBothKinds) {
  const long before = allocations_so_far();
  int* volatile p = new int(3);
  delete p;
  void* volatile m = std::malloc(16);
  std::free(m);
  EXPECT_EQ(allocations_so_far() - before, 2);
}

TEST(CycleAllocations, TenThousandCyclesAllocateNothing) {
  const auto file = latctl::config::load_vehicle_file(latctl::test::vehicle_config("lincoln_mkz").string());
  auto table = std::make_unique<latctl::core::GainTable>();
  ASSERT_EQ(latctl::builtin_gains::load(*table), latctl::core::GainTable::Status::kOk);
  auto fw = std::make_unique<app::FwCycle>();
  ASSERT_TRUE(fw->configure(file.vehicle, latctl::core::ControllerParams{}, *table).ok());
  latctl::hal::ManualClock clock{5'000'000'000};
  latctl::hal::MemoryBus bus{"alloc", clock};
  auto endpoint = bus.connect("fw");
  ASSERT_TRUE(endpoint->open());
  ASSERT_TRUE(endpoint->activate());
  hf::ScriptedCar car(bus);
  fw->start(clock.now_ns());

  latctl::hal::CanFrame corrupt = hf::vehicle_dynamics(0, 10.0, 0.0);
  corrupt.data[3] ^= 0x40;
  const latctl::hal::CanFrame foreign = hf::base(0x25, 8, 0);

  const long before = allocations_so_far();
  std::uint64_t active_cycles = 0;
  for (std::uint64_t tick = 0; tick < 10'000; ++tick) {
    const std::uint64_t phase = tick % 2000;
    car.state.lka_switch = phase > 20 && phase < 1500;          // engage, then switch off (ramp-out)
    car.state.send_dynamics = !(phase > 1000 && phase < 1010);  // a timeout inside ACTIVE
    car.state.left_c0_m = 1.6 + 0.2 * static_cast<double>(phase % 7) / 7.0;
    car.send_tick(tick);
    if (tick % 10 == 0) (void)car.endpoint().send(corrupt);
    (void)car.endpoint().send(foreign);
    clock.advance_ns(1'000'000);
    fw->run(*endpoint, clock.now_ns(), {tick / 1000, 12'345}, 0);
    if (fw->outputs().mode == latctl::core::Mode::kActive) ++active_cycles;
    car.collect();
    if (car.received().size() > 3000) car.clear_received();
    clock.advance_ns(9'000'000);
  }
  fw->send_release(*endpoint, clock.now_ns());
  const long allocations = allocations_so_far() - before;

  EXPECT_EQ(allocations, 0);
  // The run exercised what it claims to.
  EXPECT_GT(active_cycles, 1000U);
  EXPECT_GE(fw->rx().frames_rejected(), 1000U);
  EXPECT_GT(fw->rx().stats(app::index_of(app::LatctlRx::kVehicleDynamics)).timeouts, 0U);
  EXPECT_EQ(fw->counters().cycles, 10'000U);
}

}  // namespace
