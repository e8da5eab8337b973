// JSON pieces shared by the replay summary and latctl-fw's exit statistics.
#include "latctl/app/fw_report.hpp"

#include <array>
#include <charconv>
#include <cmath>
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

std::string json_string(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          (void)std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

void JsonObject::key(std::string_view k) {
  if (!body_.empty()) body_ += ", ";
  body_ += json_string(k);
  body_ += ": ";
}

JsonObject& JsonObject::add(std::string_view k, std::uint64_t v) {
  key(k);
  body_ += std::to_string(v);
  return *this;
}

JsonObject& JsonObject::add(std::string_view k, std::int64_t v) {
  key(k);
  body_ += std::to_string(v);
  return *this;
}

JsonObject& JsonObject::add(std::string_view k, double v) {
  key(k);
  if (!std::isfinite(v)) {
    body_ += "null";
    return *this;
  }
  // Shortest text that reads back as the same double: stable across runs and platforms.
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  body_.append(buf.data(), r.ptr);
  return *this;
}

JsonObject& JsonObject::add(std::string_view k, bool v) {
  key(k);
  body_ += v ? "true" : "false";
  return *this;
}

JsonObject& JsonObject::add(std::string_view k, std::string_view v) {
  key(k);
  body_ += json_string(v);
  return *this;
}

JsonObject& JsonObject::add_raw(std::string_view k, const std::string& json) {
  key(k);
  body_ += json;
  return *this;
}

JsonObject time_in_mode_json(const CycleCounters& c, std::int64_t period_ns) {
  JsonObject o;
  for (std::size_t m = 0; m < c.cycles_in_mode.size(); ++m) {
    // Integer nanoseconds, then one correctly rounded division: 30 cycles print as 0.3 (a product with 1e-9
    // would print 0.30000000000000004).
    const std::int64_t ns = static_cast<std::int64_t>(c.cycles_in_mode[m]) * period_ns;
    o.add(core::to_string(static_cast<core::Mode>(m)), static_cast<double>(ns) / 1e9);
  }
  return o;
}

JsonObject faults_seen_json(const CycleCounters& c) {
  JsonObject o;
  for (unsigned b = 0; b < c.cycles_with_fault_bit.size(); ++b) {
    if (c.cycles_with_fault_bit[b] != 0) o.add(fault_bit_name(b), c.cycles_with_fault_bit[b]);
  }
  return o;
}

JsonObject rejections_json(const RxChecker& rx) {
  JsonObject o;
  for (std::size_t i = 0; i < kRxResultCount; ++i) {
    const auto r = static_cast<RxResult>(i);
    if (is_rejected(r) && rx.total(r) != 0) o.add(to_string(r), rx.total(r));
  }
  return o;
}

JsonObject tx_guard_json(const TxGuardStats& g) {
  JsonObject o;
  o.add("frames", g.frames);
  o.add("interventions", g.interventions);
  JsonObject by;
  for (std::size_t i = 1; i < kTxGuardReasons; ++i) by.add(to_string(static_cast<TxGuardReason>(i)), g.by_reason[i]);
  o.add("by_reason", by);
  o.add("last_reason", to_string(g.last_reason));
  return o;
}

JsonObject per_message_json(const RxChecker& rx, const Port& port) {
  JsonObject o;
  for (std::size_t i = 0; i < rx.size(); ++i) {
    const auto index = static_cast<std::uint8_t>(i);
    const RxMessageStats& s = rx.stats(index);
    std::uint64_t rejected = 0;
    for (std::size_t r = 0; r < kRxResultCount; ++r) {
      if (is_rejected(static_cast<RxResult>(r))) rejected += s.by_result[r];
    }
    JsonObject m;
    if (i < port.message_count) {
      m.add("name", std::string(port.message_name(i)));
      m.add("bus", std::string(port.bus_names[rx.bus(index)].data()));
    }
    m.add("accepted", s.by_result[static_cast<std::size_t>(RxResult::kAccepted)]);
    m.add("rejected", rejected);
    m.add("timeouts", s.timeouts);
    m.add("e2e_failure_onsets", s.e2e_failure_onsets);
    m.add("frames_lost", s.frames_lost);
    JsonObject by_class;
    for (std::size_t r = 0; r < kRxResultCount; ++r) {
      if (is_rejected(static_cast<RxResult>(r)) && s.by_result[r] != 0) {
        by_class.add(to_string(static_cast<RxResult>(r)), s.by_result[r]);
      }
    }
    m.add("rejected_by_class", by_class);
    // The id, with the bus for a port on several buses (the same id may be on both).
    char id[32];
    if (port.bus_count > 1) {
      (void)std::snprintf(id, sizeof id, "%s:0x%03X", port.bus_names[rx.bus(index)].data(),
                          static_cast<unsigned>(rx.desc(index).id));
    } else {
      (void)std::snprintf(id, sizeof id, "0x%03X", static_cast<unsigned>(rx.desc(index).id));
    }
    o.add(id, m);
  }
  return o;
}

}  // namespace latctl::app
