// JSON pieces shared by the replay summary and latctl-fw's exit statistics.
#include "latctl/app/fw_report.hpp"

#include <array>
#include <cstdio>

#include "latctl/core/outputs.hpp"

namespace latctl::app {

namespace fb = core::fault_bit;

namespace {

struct BitName {
  std::uint16_t bit;
  const char* name;
};
// Names as the constants in core/outputs.hpp; the static_asserts keep the order tied to them.
constexpr std::array<BitName, 16> kFaultBits{{
    {fb::speed_invalid, "speed_invalid"},
    {fb::yaw_rate_invalid, "yaw_rate_invalid"},
    {fb::eps_invalid, "eps_invalid"},
    {fb::request_invalid, "request_invalid"},
    {fb::lane_left_invalid, "lane_left_invalid"},
    {fb::lane_right_invalid, "lane_right_invalid"},
    {fb::lane_degraded, "lane_degraded"},
    {fb::lane_lost, "lane_lost"},
    {fb::time_invalid, "time_invalid"},
    {fb::e2e_failure, "e2e_failure"},
    {fb::internal_non_finite, "internal_non_finite"},
    {fb::eps_fault, "eps_fault"},
    {fb::driver_override, "driver_override"},
    {fb::limit_active, "limit_active"},
    {fb::limit_conflict, "limit_conflict"},
    {fb::fault_latched, "fault_latched"},
}};
constexpr bool bits_in_order() {
  for (std::size_t i = 0; i < kFaultBits.size(); ++i) {
    if (kFaultBits[i].bit != (1U << i)) return false;
  }
  return true;
}
static_assert(bits_in_order(), "core::fault_bit changed: update kFaultBits");

}  // namespace

const char* fault_bit_name(unsigned bit) noexcept { return bit < kFaultBits.size() ? kFaultBits[bit].name : "?"; }

config::JsonWriter report_writer() {
  return config::JsonWriter(config::JsonWriter::Layout::kOneLine, config::JsonWriter::Numbers::kShortest);
}

void write_time_in_mode(config::JsonWriter& w, const CycleCounters& c, std::int64_t period_ns) {
  w.begin_object();
  for (std::size_t m = 0; m < c.cycles_in_mode.size(); ++m) {
    // Integer nanoseconds, then one correctly rounded division: 30 cycles print as 0.3 (a product with 1e-9
    // would print 0.30000000000000004).
    const std::int64_t ns = static_cast<std::int64_t>(c.cycles_in_mode[m]) * period_ns;
    w.key(core::to_string(static_cast<core::Mode>(m))).value(static_cast<double>(ns) / 1e9);
  }
  w.end_object();
}

void write_faults_seen(config::JsonWriter& w, const CycleCounters& c) {
  w.begin_object();
  for (unsigned b = 0; b < c.cycles_with_fault_bit.size(); ++b) {
    if (c.cycles_with_fault_bit[b] != 0) w.key(fault_bit_name(b)).value(c.cycles_with_fault_bit[b]);
  }
  w.end_object();
}

void write_rejections(config::JsonWriter& w, const RxChecker& rx) {
  w.begin_object();
  for (std::size_t i = 0; i < kRxResultCount; ++i) {
    const auto r = static_cast<RxResult>(i);
    if (is_rejected(r) && rx.total(r) != 0) w.key(to_string(r)).value(rx.total(r));
  }
  w.end_object();
}

void write_tx_guard(config::JsonWriter& w, const TxGuardStats& g) {
  w.begin_object();
  w.key("frames").value(g.frames);
  w.key("interventions").value(g.interventions);
  w.key("by_reason").begin_object();
  for (std::size_t i = 1; i < kTxGuardReasons; ++i) {
    w.key(to_string(static_cast<TxGuardReason>(i))).value(g.by_reason[i]);
  }
  w.end_object();
  w.key("last_reason").value(to_string(g.last_reason));
  w.end_object();
}

void write_per_message(config::JsonWriter& w, const RxChecker& rx, const Port& port) {
  w.begin_object();
  for (std::size_t i = 0; i < rx.size(); ++i) {
    const auto index = static_cast<std::uint8_t>(i);
    const RxMessageStats& s = rx.stats(index);
    std::uint64_t rejected = 0;
    for (std::size_t r = 0; r < kRxResultCount; ++r) {
      if (is_rejected(static_cast<RxResult>(r))) rejected += s.by_result[r];
    }
    // The id, with the bus for a port on several buses (the same id may be on both).
    char id[32];
    if (port.bus_count > 1) {
      (void)std::snprintf(id, sizeof id, "%s:0x%03X", port.bus_names[rx.bus(index)].data(),
                          static_cast<unsigned>(rx.desc(index).id));
    } else {
      (void)std::snprintf(id, sizeof id, "0x%03X", static_cast<unsigned>(rx.desc(index).id));
    }
    w.key(id).begin_object();
    if (i < port.message_count) {
      w.key("name").value(port.message_name(i));
      w.key("bus").value(port.bus_names[rx.bus(index)].data());
    }
    w.key("accepted").value(s.by_result[static_cast<std::size_t>(RxResult::kAccepted)]);
    w.key("rejected").value(rejected);
    w.key("timeouts").value(s.timeouts);
    w.key("e2e_failure_onsets").value(s.e2e_failure_onsets);
    w.key("frames_lost").value(s.frames_lost);
    w.key("rejected_by_class").begin_object();
    for (std::size_t r = 0; r < kRxResultCount; ++r) {
      if (is_rejected(static_cast<RxResult>(r)) && s.by_result[r] != 0) {
        w.key(to_string(static_cast<RxResult>(r))).value(s.by_result[r]);
      }
    }
    w.end_object();
    w.end_object();
  }
  w.end_object();
}

}  // namespace latctl::app
