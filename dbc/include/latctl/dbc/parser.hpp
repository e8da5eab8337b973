// DBC parser: text -> Database. Accepts the Vector DBC dialect as real tools write it (see docs/can-interface.md
// for the list: BO_/SG_ Intel and Motorola, multiplexing M/mN/mNM and SG_MUL_VAL_, VAL_, VAL_TABLE_, multi-line
// CM_, BA_DEF_/BA_/BA_DEF_DEF_ and the _REL_ forms, SIG_VALTYPE_, SIG_GROUP_, BO_TX_BU_, extended ids, CAN FD
// lengths, CRLF, Latin-1 bytes, `//` comments, no trailing newline). Malformed input throws DbcError whose
// what() is "file:line:column: message". The parser is iterative (no recursion) and bounded: it always ends.
// What it accepts but a reader should know is a Warning with file position: unknown references, overlapping
// signals, duplicate message names, [min|max] with min > max, a signal line without receivers or with stray
// tokens after them, a lone `m` multiplexer marker, a VAL_ without its closing ';'. ParseOptions::strict refuses
// any file that draws a warning (DbcError at the first one).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "latctl/dbc/database.hpp"

namespace latctl::dbc {

// Inputs larger than this are refused before parsing (the largest real DBC here is 113 kB).
inline constexpr std::size_t kMaxDbcFileBytes = std::size_t{64} * 1024U * 1024U;

struct ParseOptions {
  bool strict = false;  // every warning is an error (the first one is thrown as DbcError)
};

// `file` is only used in messages.
[[nodiscard]] Database parse_dbc(std::string_view text, const std::string& file = "<input>",
                                 const ParseOptions& options = {});

// Reads and parses a file; an unreadable file is a DbcError at line 0.
[[nodiscard]] Database load_dbc_file(const std::filesystem::path& path, const ParseOptions& options = {});

}  // namespace latctl::dbc
