// C++ generation from a parsed DBC: constexpr SignalDesc/MessageDesc tables and, per message, a typed struct
// (fields in the DBC's physical units, named with a unit suffix, enums from VAL_ tables, bools for 1-bit
// flags) with constexpr encode/decode functions written on message_codec.hpp. CMake runs this through
// `latctl-bootstrap dbc codegen` to make latctl_messages.hpp from dbc/latctl.dbc at build time.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "latctl/dbc/database.hpp"

namespace latctl::dbc {

class CodegenError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CodegenOptions {
  std::string cpp_namespace = "latctl::dbc::generated";
  std::string node;               // the ECU the code is for: its TX set = messages it transmits, RX = the rest
  std::string source_name;        // shown in the header comment
  std::uint64_t source_hash = 0;  // hash::fnv1a64 of the DBC bytes, embedded as kSourceHash
};

// Throws CodegenError for what the generator does not support (multiplexed messages, more than 32 signals in a
// message, a unit without a name suffix, labels that are not identifiers, clashing names).
[[nodiscard]] std::string generate_cpp_header(const Database& db, const CodegenOptions& options);

}  // namespace latctl::dbc
