// After the last statement: link multiplexed signals to their multiplexer (and reject cycles), report signals
// that overlap, resolve each message's GenMsgCycleTime and the latctl E2E profile. Errors point at the message's
// BO_ line.
#include <array>
#include <string>

#include "latctl/dbc/codec.hpp"
#include "latctl/dbc/e2e.hpp"
#include "parser_impl.hpp"

namespace latctl::dbc::detail {

namespace {
const AttributeValue* find_attribute(const std::vector<NamedAttribute>& attrs, std::string_view name) {
  const AttributeValue* found = nullptr;
  for (const auto& a : attrs) {
    if (a.name == name) found = &a.value;  // the last assignment wins, as in CANdb++
  }
  return found;
}

// The payload bits a signal occupies (512 = the largest CAN FD payload), in the DBC's sawtooth numbering.
using BitMask = std::array<std::uint64_t, 8>;

BitMask bits_of(const SignalLayout& l) {
  BitMask mask{};
  std::size_t bit = l.start_bit;
  for (std::size_t i = 0; i < l.length && bit < 512; ++i) {
    mask[bit / 64] |= std::uint64_t{1} << (bit % 64);
    if (l.order == ByteOrder::kIntel) {
      ++bit;
    } else if (bit % 8 == 0) {
      bit += 15;  // Motorola: from bit 0 of a byte on to bit 7 of the next
    } else {
      --bit;
    }
  }
  return mask;
}

bool intersect(const BitMask& a, const BitMask& b) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    if ((a[i] & b[i]) != 0) return true;
  }
  return false;
}

bool disjoint(const std::vector<MuxRange>& a, const std::vector<MuxRange>& b) {
  for (const auto& x : a) {
    for (const auto& y : b) {
      if (x.low <= y.high && y.low <= x.high) return false;
    }
  }
  return true;
}
}  // namespace

void Parser::resolve() {
  const AttributeDefinition* cycle_def = nullptr;
  const AttributeDefinition* e2e_def = nullptr;
  for (const auto& d : db_.attribute_definitions) {
    if (d.name == "GenMsgCycleTime") cycle_def = &d;
    if (d.name == kE2EAttribute) e2e_def = &d;
  }
  for (auto& m : db_.messages) {
    resolve_multiplexing(m);
    check_overlaps(m);
    resolve_cycle_time(m, cycle_def);
    resolve_e2e(m, e2e_def);
  }
}

void Parser::resolve_multiplexing(Message& m) {
  std::optional<std::size_t> plain;  // the message's 'M' signal when there is exactly one
  std::size_t plain_count = 0;
  for (std::size_t i = 0; i < m.signals.size(); ++i) {
    if (m.signals[i].is_multiplexer && !m.signals[i].mux_value) {
      ++plain_count;
      plain = i;
    }
  }
  for (auto& s : m.signals) {
    if (!s.mux_value || s.extended_mux) continue;
    if (plain_count == 0) {
      lex_.fail(s.line, 1,
                "signal '" + s.name + "' of message '" + m.name + "' is multiplexed (m" + std::to_string(*s.mux_value) +
                    ") but the message has no multiplexer signal (M)");
    }
    if (plain_count > 1) {
      lex_.fail(s.line, 1,
                "signal '" + s.name + "' of message '" + m.name +
                    "' is multiplexed but the message has several multiplexers and no SG_MUL_VAL_ for it");
    }
    s.multiplexer = plain;
  }
  // Every chain of multiplexers must end within kMaxMuxDepth links (real files cascade two or three levels). The
  // bound also keeps the run-time presence check linear and catches cycles.
  for (const auto& s : m.signals) {
    std::size_t depth = 0;
    std::optional<std::size_t> at = s.multiplexer;
    while (at) {
      if (++depth > kMaxMuxDepth) {
        lex_.fail(s.line, 1,
                  "multiplexer chain of signal '" + s.name + "' in message '" + m.name +
                      "' is a cycle or deeper than " + std::to_string(kMaxMuxDepth) + " levels");
      }
      at = m.signals[*at].multiplexer;
    }
  }
}

// Two signals share a frame unless some multiplexer selects them under disjoint values (at any level of a
// cascade); sharing bits then means one of them is decoded from the other's.
void Parser::check_overlaps(const Message& m) {
  std::vector<BitMask> masks;
  masks.reserve(m.signals.size());
  for (const auto& s : m.signals) masks.push_back(bits_of(s.desc.layout));
  auto exclusive = [&](std::size_t a, std::size_t b) {
    for (std::optional<std::size_t> ca = a; ca && m.signals[*ca].multiplexer; ca = m.signals[*ca].multiplexer) {
      const std::size_t mux = *m.signals[*ca].multiplexer;
      for (std::optional<std::size_t> cb = b; cb && m.signals[*cb].multiplexer; cb = m.signals[*cb].multiplexer) {
        if (*m.signals[*cb].multiplexer == mux && disjoint(m.signals[*ca].mux_ranges, m.signals[*cb].mux_ranges)) {
          return true;
        }
      }
    }
    return false;
  };
  for (std::size_t j = 1; j < m.signals.size(); ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      if (!intersect(masks[i], masks[j]) || exclusive(i, j)) continue;
      warn(m.signals[j].line, 1,
           "signal '" + m.signals[j].name + "' overlaps signal '" + m.signals[i].name + "' (line " +
               std::to_string(m.signals[i].line) + ") in message '" + m.name + "'");
    }
  }
}

void Parser::resolve_cycle_time(Message& m, const AttributeDefinition* def) {
  const AttributeValue* v = find_attribute(m.attributes, "GenMsgCycleTime");
  if (!v && def && def->default_value) v = &*def->default_value;
  if (!v) return;
  if (v->is_string || v->number < 0.0 || v->number > 4294967295.0 ||
      v->number != static_cast<double>(static_cast<std::uint64_t>(v->number))) {
    lex_.fail(m.line, 1, "GenMsgCycleTime of message '" + m.name + "' is not a whole number of milliseconds");
  }
  m.cycle_time_ms = static_cast<std::uint32_t>(v->number);
}

void Parser::resolve_e2e(Message& m, const AttributeDefinition* def) {
  const AttributeValue* v = find_attribute(m.attributes, kE2EAttribute);
  if (!v && def && def->default_value) v = &*def->default_value;
  if (!v) return;
  std::string label;
  if (v->is_string) {
    label = v->text;
  } else if (def && def->type == AttributeType::kEnum && v->number >= 0.0 &&
             v->number < static_cast<double>(def->enum_values.size())) {
    label = def->enum_values[static_cast<std::size_t>(v->number)];
  }
  if (label == kE2ENoneLabel) return;
  if (label != kE2ECrcLabel) {
    lex_.fail(m.line, 1,
              "message '" + m.name + "': unknown " + std::string(kE2EAttribute) + " value (expected \"" +
                  std::string(kE2ENoneLabel) + "\" or \"" + std::string(kE2ECrcLabel) + "\")");
  }
  const Signal* crc = m.find_signal("CHECKSUM");
  const Signal* counter = m.find_signal("COUNTER");
  if (!crc || !counter) {
    lex_.fail(
        m.line, 1,
        "message '" + m.name + "' declares " + std::string(kE2ECrcLabel) + " but lacks a CHECKSUM or COUNTER signal");
  }
  const SignalLayout& c = crc->desc.layout;
  const bool byte_aligned = c.length == 8 && !c.is_signed && c.value_type == ValueType::kInteger &&
                            ((c.order == ByteOrder::kIntel && c.start_bit % 8 == 0) ||
                             (c.order == ByteOrder::kMotorola && c.start_bit % 8 == 7));
  if (!byte_aligned) lex_.fail(crc->line, 1, "CHECKSUM of message '" + m.name + "' must be one whole unsigned byte");
  E2EDesc e;
  e.profile = E2EProfile::kCrc8J1850Counter4;
  e.checksum_byte = static_cast<std::uint8_t>(c.start_bit / 8);
  e.counter = counter->desc.layout;
  if (!e2e_is_valid(e, m.length)) {
    lex_.fail(
        counter->line, 1,
        "COUNTER of message '" + m.name + "' must be 4 unsigned bits inside the message, apart from the CHECKSUM byte");
  }
  m.e2e = e;
}

}  // namespace latctl::dbc::detail
