// The HAL's hot paths allocate nothing: the allocation counter (malloc and operator new, tests/support) around
// each path in steady state.
#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <string_view>

#include "latctl/hal/candump.hpp"
#include "latctl/hal/memory_bus.hpp"
#include "latctl/hal/periodic_timer.hpp"
#include "latctl/hal/socketcan_logic.hpp"
#include "support/alloc_counter.hpp"
#include "support/test_paths.hpp"

using namespace latctl::hal;
namespace cd = latctl::hal::candump;

namespace {
long now() { return static_cast<long>(latctl::test::allocation_count()); }

class Allocations {
 public:
  Allocations() : start_(now()) {}
  [[nodiscard]] long count() const { return now() - start_; }

 private:
  long start_;
};
}  // namespace

TEST(NoAllocation, CounterSeesAllocations) {
  Allocations a;
  int* volatile p = new int(3);  // volatile: the compiler may not elide the new/delete pair
  delete p;
  EXPECT_EQ(a.count(), 1);  // the harness itself works
  void* volatile m = std::malloc(16);
  std::free(m);
  EXPECT_EQ(a.count(), 2);
}

TEST(NoAllocation, CandumpParseAndFormat) {
  constexpr std::array<std::string_view, 5> lines{"(1533226487.584930) can0 260#08FFFB0000001884",
                                                  "(1.000000000) vcan0 12345678##1"
                                                  "00112233445566778899AABB",
                                                  "(1.000000) can0 123#R8_D",
                                                  "DROPCOUNT: dropped 3 CAN frames on 'can0' socket (total drops 7)",
                                                  "(1.000000) can0 1G3#11"};
  std::array<char, cd::kMaxFormattedLine> buf{};
  Allocations a;
  for (int rep = 0; rep < 100; ++rep) {
    for (std::string_view l : lines) {
      cd::ParsedLine p;
      (void)cd::parse_line(l, p);
      if (p.kind == cd::LineKind::kFrame) (void)cd::format_line(p.frame, p.interface_name, buf);
    }
  }
  EXPECT_EQ(a.count(), 0);
}

TEST(NoAllocation, MemoryAndNullBusSendReceive) {
  ManualClock clock;
  MemoryBus bus("sim", clock);
  auto x = bus.connect("x", {.queue_capacity = 64});
  auto y = bus.connect("y", {.queue_capacity = 64});
  NullBus null;
  for (CanBus* b : {static_cast<CanBus*>(x.get()), static_cast<CanBus*>(y.get()), static_cast<CanBus*>(&null)}) {
    ASSERT_TRUE(b->open());
    ASSERT_TRUE(b->activate());
  }
  std::array<CanFrame, 16> out{};
  CanFrame f;
  f.id = 0x200;
  f.len = 8;
  Allocations a;
  for (int cycle = 0; cycle < 1000; ++cycle) {
    clock.advance_ns(10'000'000);
    (void)x->send(f);
    (void)y->send(f);
    (void)null.send(f);
    (void)x->receive(out);
    (void)y->receive(out);
    (void)null.receive(out);
  }
  EXPECT_EQ(a.count(), 0);
}

TEST(NoAllocation, SocketCanLogicAndTimer) {
  const std::array<socketcan::RxId, 3> ids{{{0x100, false}, {0x110, false}, {0x766, false}}};
  std::array<can_filter, 8> filters{};
  BusHealth h;
  PeriodicTimer t(100'000);
  t.start();
  Allocations a;
  (void)socketcan::build_filters(ids, filters);
  can_frame ef{};
  ef.can_id = 0x20000044U;
  ef.len = 8;
  socketcan::apply_error_frame(socketcan::decode_error_frame(ef), h);
  (void)socketcan::account_send_error(105 /* ENOBUFS */, h);
  socketcan::KernelFrame k;
  CanFrame f;
  f.len = 8;
  (void)socketcan::to_kernel(f, false, k);
  (void)socketcan::from_kernel(k, sizeof(can_frame), 0, f);
  for (int i = 0; i < 3; ++i) (void)t.wait();
  EXPECT_EQ(a.count(), 0);
}

TEST(NoAllocation, LogReaderInSteadyState) {
  const auto dir = latctl::test::can_data_dir();
  if (!dir) GTEST_SKIP() << latctl::test::can_data_missing_message();
  cd::LogReader reader(*dir / "comma2k19_rav4" / "toyota_rav4_comma2k19.log");
  cd::LogRecord r;
  ASSERT_TRUE(reader.next(r));  // the first line sizes the line buffer
  Allocations a;
  std::size_t n = 1;
  while (reader.next(r)) ++n;
  EXPECT_EQ(n, 49404U);
  EXPECT_EQ(a.count(), 0);  // interface names fit std::string's small buffer; the line buffer is reused
}

TEST(NoAllocation, LogReaderViewsInSteadyState) {
  const auto dir = latctl::test::can_data_dir();
  if (!dir) GTEST_SKIP() << latctl::test::can_data_missing_message();
  cd::LogReader reader(*dir / "comma2k19_rav4" / "toyota_rav4_comma2k19.log");
  cd::LogView v;
  Allocations a;  // the read buffer is taken at construction; lines are views into it
  std::size_t n = 0;
  while (reader.next(v)) ++n;
  EXPECT_EQ(n, 49404U);
  EXPECT_EQ(a.count(), 0);
}
