// After configure(), 10 000 controller steps through every path (engage, limits, late camera frames, lane loss
// and dead-reckoning hold, ramp-out, override, faults, garbage inputs, time jumps) make no heap allocation:
// malloc/calloc/realloc and every operator new are replaced in this test binary and counted.
// (tests/support/alloc_counter.cpp; under AddressSanitizer its allocator hooks count.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>

#include "controller_test_support.hpp"
#include "latctl/core/controller.hpp"

#include "support/alloc_counter.hpp"

namespace {
long allocations_so_far() { return static_cast<long>(latctl::test::allocation_count()); }
}  // namespace

namespace latctl::core {
namespace {

using testing::constant_table;
using testing::mkz;

TEST(ControllerAllocations, TheCounterSeesAllocations) {
  const long before = allocations_so_far();
  int* volatile p = new int(3);
  delete p;
  EXPECT_EQ(allocations_so_far() - before, 1);
  void* volatile m = std::malloc(16);
  std::free(m);
  EXPECT_EQ(allocations_so_far() - before, 2);
}

// Deterministic inputs for cycle k, walking through every mode and failure class; pure arithmetic (no heap).
Inputs scenario(int k, double swa_meas_deg) {
  const double t = 50.0 + 0.01 * k;
  Inputs in = testing::straight_inputs(t, 15.0 + 10.0 * std::sin(0.001 * k), 0.4 * std::cos(0.002 * k), swa_meas_deg);
  in.yaw_rate_rad_s = 0.01 * std::sin(0.01 * k);
  // 20 Hz camera, 60 ms late, on a gentle curve.
  const int frame = (k / 5) * 5 - 6;
  in.left_lane.arrival_time_s = 50.0 + 0.01 * frame;
  in.right_lane.arrival_time_s = in.left_lane.arrival_time_s;
  in.left_lane.c2_per_m = in.right_lane.c2_per_m = 0.001 * std::sin(0.003 * k);
  const int phase = (k / 500) % 20;
  switch (phase) {
    case 3: in.left_lane.health = Health::kStale; break;                           // degraded
    case 4: in.left_lane.health = in.right_lane.health = Health::kInvalid; break;  // lane lost, hold, ramp-out
    case 5: in.driver_torque_nm = (k % 500) < 100 ? 0.0 : 3.0; break;              // override
    case 6: in.speed_health = Health::kStale; break;                               // ramp-out
    case 7:
      in.e2e.eps_status = (k % 500) < 50;
      in.lka_request = (k % 500) > 200;
      break;  // fault, latch, re-arm
    case 8: in.eps_state = EpsState::kFault; break;
    case 9: in.speed_mps = std::numeric_limits<double>::quiet_NaN(); break;  // garbage
    case 10: in.left_lane.c0_m = std::numeric_limits<double>::infinity(); break;
    case 11: in.swa_meas_deg = 1e300; break;
    case 12: in.time_s = (k % 50 == 0) ? t - 3.0 : t; break;  // clock jumps back
    case 13: in.time_s = (k % 100 == 0) ? std::numeric_limits<double>::quiet_NaN() : t; break;
    case 14:
      in.speed_mps = 4.5 + 0.5 * std::sin(0.05 * k);
      in.swa_meas_deg = 150.0;
      break;                                                         // low speed, big angle
    case 15: in.speed_mps = 38.0 + 5.0 * std::sin(0.02 * k); break;  // out of range at times
    case 16:
      in.eps_state = static_cast<EpsState>(9);
      in.right_lane.quality = 200;
      break;
    default: break;
  }
  return in;
}

void ten_thousand_steps_allocate_nothing(bool kalman) {
  static Controller ctl;  // static: ~120 KB (the gain table and the estimator's history) is not for the stack
  static GainTable table = constant_table();
  ControllerParams params;
  params.estimator_kalman = kalman;
  const long before_configure = allocations_so_far();
  ASSERT_EQ(ctl.configure(mkz(), params, table), ConfigureStatus::kOk);
  EXPECT_EQ(allocations_so_far() - before_configure, 0) << "configure() allocates too";

  Outputs out;
  double swa = 0.0;
  int modes[5] = {0, 0, 0, 0, 0};
  const long before = allocations_so_far();
  for (int k = 0; k < 10000; ++k) {
    ctl.step(scenario(k, swa), out);
    if (out.steer_request) swa = out.swa_cmd_deg;
    ++modes[static_cast<int>(out.mode)];
  }
  const long allocations = allocations_so_far() - before;
  EXPECT_EQ(allocations, 0);
  // Every mode was visited, so every path ran.
  for (int m = 0; m < 5; ++m) EXPECT_GT(modes[m], 0) << to_string(static_cast<Mode>(m));
}

TEST(ControllerAllocations, TenThousandStepsAfterConfigureAllocateNothing) {
  ten_thousand_steps_allocate_nothing(false);
}

// The Kalman estimator (its history, its replay from a frame's exposure, the matrix exponential) as well.
TEST(ControllerAllocations, TenThousandStepsWithTheKalmanEstimatorAllocateNothing) {
  ten_thousand_steps_allocate_nothing(true);
}

}  // namespace
}  // namespace latctl::core
