// The binary gain-table format (the file `latctl gaingen --table` writes and the firmware loads at start-up):
// encode into and decode from a byte span. No I/O here: the caller reads or writes the file. Layout, all
// little-endian (docs/gain-table.md):
//   0  char[8]  magic "LATCTLGT"
//   8  u32      format version (kGainBlobVersion)
//  12  u32      entry count n (2..kGainTableCapacity)
//  16  u64      input hash (FNV-1a 64 of the generator's inputs; identifies what the table was built from)
//  24  f64      sample period the gains were solved for, s
//  32  f64[n]   grid speeds, m/s, strictly increasing
//  32+8n f64[n][4] K rows (k_ed, k_ed_dot, k_ephi, k_ephi_dot)
//  32+40n u32   CRC-32 of every byte before it
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "latctl/core/gain_table.hpp"

namespace latctl::core {

inline constexpr std::array<char, 8> kGainBlobMagic{'L', 'A', 'T', 'C', 'T', 'L', 'G', 'T'};
// Version 2 added the period. A version 1 file (no period, a hash over fewer inputs) is refused as bad_version.
inline constexpr std::uint32_t kGainBlobVersion = 2;
inline constexpr std::size_t kGainBlobHeaderBytes = 32;
// Periods a table may carry: positive, at most one second (a control loop, not a planner).
inline constexpr double kGainBlobMaxPeriod_s = 1.0;

[[nodiscard]] constexpr std::size_t gain_blob_size(std::size_t entries) noexcept {
  return kGainBlobHeaderBytes + entries * 8 * 5 + 4;
}

enum class BlobStatus {
  kOk,
  kBufferTooSmall,  // encode: output span shorter than gain_blob_size(n)
  kTruncated,       // fewer bytes than the header or than the entry count requires
  kBadMagic,
  kBadVersion,
  kBadEntryCount,  // n < 2 or n > capacity
  kTrailingBytes,  // more bytes than the entry count requires
  kBadCrc,
  kBadPeriod,     // period not finite or outside (0, kGainBlobMaxPeriod_s]
  kNonFinite,     // a speed or gain is NaN or infinite
  kNotMonotonic,  // grid speeds not strictly increasing
  kOutOfRange,    // a speed or gain outside the GainTable plausibility bounds
  kInvalidTable,  // encode: speeds/gains the GainTable itself would reject
};

struct BlobResult {
  BlobStatus status = BlobStatus::kOk;
  std::size_t entry = 0;         // offending entry for non_finite / not_monotonic
  std::uint32_t version = 0;     // version found in the file (bad_version) or decoded
  std::uint32_t entries = 0;     // entry count found in the file
  std::uint64_t input_hash = 0;  // decoded input hash
  double period_s = 0.0;         // decoded period
  [[nodiscard]] bool ok() const noexcept { return status == BlobStatus::kOk; }
};

// Static description of a status, for the caller's error message.
[[nodiscard]] const char* to_string(BlobStatus s) noexcept;

// Writes the table into out[0 .. gain_blob_size(n)). Validates like GainTable::assign (and the period) first.
[[nodiscard]] BlobResult encode_gain_table(std::span<const double> speeds_mps, std::span<const GainRow> gains,
                                           const GainTableIdentity& identity, std::span<std::byte> out) noexcept;

// Validates every field (the checks run in the order of the enum: a file is rejected for its first problem),
// then loads the table and its identity (hash, period) into `table`. On any error `table` is left exactly as it
// was.
[[nodiscard]] BlobResult decode_gain_table(std::span<const std::byte> bytes, GainTable& table) noexcept;

}  // namespace latctl::core
