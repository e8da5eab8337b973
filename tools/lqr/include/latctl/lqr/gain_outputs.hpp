// What `latctl gaingen` writes, as in-memory text/bytes (the caller decides where and when to write them):
// the CSV, the generated C++ header and the binary table, the last two with the grid's identity (the input hash
// of config/gain_identity.hpp and the period) that ties them to their inputs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "latctl/config/vehicle_file.hpp"
#include "latctl/lqr/lqr.hpp"

namespace latctl::lqr {

inline constexpr const char* kGainCsvHeader = "speed_mps,k_ed,k_ed_dot,k_ephi,k_ephi_dot";

// Header line plus one row per grid speed, every number %.17g (round-trips exactly).
[[nodiscard]] std::string gains_csv(const GainGrid& grid);

// A self-contained C++ header: constexpr grid and K rows plus metadata, in namespace
// latctl::builtin_gains::generated. `source` (the vehicle file's name) is recorded as kSourceFile, for the
// firmware's messages about the built-in table.
[[nodiscard]] std::string gains_header(const std::string& vehicle_name, const config::LqrSettings& s,
                                       const GainGrid& grid, const std::string& source);

// The binary table (core/gain_table_blob.hpp format) with grid.identity. Throws LqrError if the core encoder
// refuses the grid.
[[nodiscard]] std::vector<std::byte> gains_blob(const GainGrid& grid);

// Backslash-escapes quotes, backslashes and control characters for a C++ string literal.
[[nodiscard]] std::string cpp_escape(const std::string& s);

// "%.17g", plus ".0" when that reads as an integer, so the text is a double literal in C++ and Python alike.
[[nodiscard]] std::string exact_double(double x);

}  // namespace latctl::lqr
