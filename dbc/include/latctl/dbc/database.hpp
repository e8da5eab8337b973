// The run-time model of a parsed DBC file: nodes, messages, signals (each with the engine's SignalDesc),
// value tables, comments, attribute definitions and values, multiplexing. Built by parse_dbc() (parser.hpp);
// it allocates and is meant for tools and start-up, never for the 100 Hz cycle.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "latctl/dbc/signal_desc.hpp"

namespace latctl::dbc {

// A malformed DBC: what() is "file:line:column: message".
class DbcError : public std::runtime_error {
 public:
  DbcError(std::string file, std::size_t line, std::size_t column, const std::string& message);
  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  [[nodiscard]] std::size_t line() const noexcept { return line_; }
  [[nodiscard]] std::size_t column() const noexcept { return column_; }
  [[nodiscard]] const std::string& message() const noexcept { return message_; }

 private:
  std::string file_;
  std::size_t line_;
  std::size_t column_;
  std::string message_;
};

// Something the parser accepted but a reader should know (an unknown reference, a non-standard length, ...).
struct Warning {
  std::size_t line = 0;
  std::size_t column = 0;
  std::string message;
};

struct ValueDescription {
  std::int64_t value = 0;
  std::string label;  // bytes as in the file (may be Latin-1; see text.hpp)
};

struct ValueTable {
  std::string name;
  std::vector<ValueDescription> values;
};

// An attribute value as written: a number or a string (ENUM values are written as their index).
struct AttributeValue {
  bool is_string = false;
  double number = 0.0;
  std::string text;
};

struct NamedAttribute {
  std::string name;
  AttributeValue value;
};

enum class AttributeObject : std::uint8_t { kNetwork, kNode, kMessage, kSignal, kEnvVar, kRelation };
enum class AttributeType : std::uint8_t { kInt, kHex, kFloat, kString, kEnum };

struct AttributeDefinition {
  std::string name;
  AttributeObject object = AttributeObject::kNetwork;
  AttributeType type = AttributeType::kInt;
  double minimum = 0.0;
  double maximum = 0.0;
  std::vector<std::string> enum_values;
  std::optional<AttributeValue> default_value;
};

// Inclusive range of multiplexer raw values (SG_MUL_VAL_ "lo-hi").
struct MuxRange {
  std::uint64_t low = 0;
  std::uint64_t high = 0;
};

struct Signal {
  std::string name;
  SignalDesc desc{};
  std::string unit;
  std::vector<std::string> receivers;
  std::string comment;
  std::vector<ValueDescription> values;  // VAL_
  std::vector<NamedAttribute> attributes;

  // Multiplexing. A signal is active in a frame when it has no multiplexer, or when its multiplexer is active
  // and the multiplexer's raw value is in mux_ranges.
  bool is_multiplexer = false;             // 'M' or 'mNM'
  std::optional<std::uint64_t> mux_value;  // 'mN'
  std::vector<MuxRange> mux_ranges;        // from mN, or from SG_MUL_VAL_ (which takes precedence)
  std::optional<std::size_t> multiplexer;  // index into Message::signals
  bool extended_mux = false;               // multiplexer and ranges given by SG_MUL_VAL_

  std::size_t line = 0;
};

struct Message {
  std::uint32_t id = 0;  // 11 or 29 bits, without the DBC's bit-31 flag
  bool extended = false;
  std::uint32_t file_id = 0;  // the id as written in the file (references in CM_, BA_, VAL_ use it)
  std::string name;
  std::uint8_t length = 0;
  std::string transmitter;
  std::vector<std::string> extra_transmitters;  // BO_TX_BU_
  std::vector<Signal> signals;
  std::string comment;
  std::vector<NamedAttribute> attributes;
  std::optional<std::uint32_t> cycle_time_ms;  // GenMsgCycleTime (BA_, else BA_DEF_DEF_); absent: not declared
  E2EDesc e2e{};                               // from the LatctlE2EProfile attribute
  std::size_t line = 0;

  [[nodiscard]] bool is_fd() const noexcept { return length > 8; }
  [[nodiscard]] bool is_multiplexed() const noexcept;
  [[nodiscard]] const Signal* find_signal(const std::string& signal_name) const noexcept;
};

struct Node {
  std::string name;
  std::string comment;
  std::vector<NamedAttribute> attributes;
};

struct SignalGroup {
  std::uint32_t message_id = 0;
  std::string name;
  std::vector<std::string> signals;
};

class Database {
 public:
  std::string file;  // name used in messages
  std::string version;
  std::string comment;  // CM_ "..." without an object
  std::vector<Node> nodes;
  std::vector<Message> messages;
  std::vector<ValueTable> value_tables;
  std::vector<AttributeDefinition> attribute_definitions;
  std::vector<NamedAttribute> network_attributes;
  std::vector<SignalGroup> signal_groups;
  std::vector<Warning> warnings;

  // Lookup by the frame's identifier; index rebuilt by reindex() (the parser calls it).
  [[nodiscard]] const Message* find_message(std::uint32_t id, bool extended) const noexcept;
  [[nodiscard]] const Message* find_message(const std::string& name) const noexcept;
  void reindex();

  [[nodiscard]] std::size_t signal_count() const noexcept;

 private:
  std::unordered_map<std::uint64_t, std::size_t> by_frame_id_;
  std::unordered_map<std::string, std::size_t> by_name_;
};

// The DBC spelling of a message id: bit 31 set for extended frames.
[[nodiscard]] constexpr std::uint32_t dbc_id(std::uint32_t id, bool extended) noexcept {
  return extended ? (id | 0x80000000U) : id;
}

}  // namespace latctl::dbc
