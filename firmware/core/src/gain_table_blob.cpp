// Binary gain table: explicit little-endian field access (no struct overlay, so no padding, alignment or host
// byte-order assumptions), every check before the table is touched.
#include "latctl/core/gain_table_blob.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

#include "latctl/core/crc32.hpp"

namespace latctl::core {

namespace {

constexpr std::size_t kOffVersion = 8;
constexpr std::size_t kOffCount = 12;
constexpr std::size_t kOffHash = 16;
constexpr std::size_t kOffPeriod = 24;

bool period_ok(double p) noexcept { return std::isfinite(p) && p > 0.0 && p <= kGainBlobMaxPeriod_s; }

std::uint64_t get_le(std::span<const std::byte> b, std::size_t off, int bytes) noexcept {
  std::uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | static_cast<std::uint64_t>(b[off + static_cast<std::size_t>(i)]);
  return v;
}

void put_le(std::span<std::byte> b, std::size_t off, std::uint64_t v, int bytes) noexcept {
  for (int i = 0; i < bytes; ++i) {
    b[off + static_cast<std::size_t>(i)] = static_cast<std::byte>(v & 0xFFu);
    v >>= 8;
  }
}

double get_f64(std::span<const std::byte> b, std::size_t off) noexcept {
  return std::bit_cast<double>(get_le(b, off, 8));
}

std::size_t speed_offset(std::size_t i) noexcept { return kGainBlobHeaderBytes + 8 * i; }
std::size_t gain_offset(std::size_t n, std::size_t i, std::size_t c) noexcept {
  return kGainBlobHeaderBytes + 8 * n + 32 * i + 8 * c;
}

BlobStatus from_table_status(GainTable::Status s) noexcept {
  switch (s) {
    case GainTable::Status::kOk: return BlobStatus::kOk;
    case GainTable::Status::kNonFinite: return BlobStatus::kNonFinite;
    case GainTable::Status::kNotMonotonic: return BlobStatus::kNotMonotonic;
    case GainTable::Status::kOutOfRange: return BlobStatus::kOutOfRange;
    case GainTable::Status::kEmpty:
    case GainTable::Status::kTooMany: return BlobStatus::kBadEntryCount;
    case GainTable::Status::kSizeMismatch: return BlobStatus::kInvalidTable;
  }
  return BlobStatus::kInvalidTable;
}

}  // namespace

const char* to_string(BlobStatus s) noexcept {
  switch (s) {
    case BlobStatus::kOk: return "ok";
    case BlobStatus::kBufferTooSmall: return "output buffer too small";
    case BlobStatus::kTruncated: return "truncated (file shorter than its header and entry count require)";
    case BlobStatus::kBadMagic: return "bad magic (not a latctl gain table: expected \"LATCTLGT\")";
    case BlobStatus::kBadVersion: return "unsupported format version (this build reads version 2)";
    case BlobStatus::kBadEntryCount: return "entry count outside [2, 1024]";
    case BlobStatus::kTrailingBytes: return "trailing bytes after the CRC (file longer than its entry count requires)";
    case BlobStatus::kBadCrc: return "CRC-32 mismatch (file corrupted)";
    case BlobStatus::kBadPeriod: return "sample period not finite or outside (0, 1] s";
    case BlobStatus::kNonFinite: return "non-finite speed or gain (NaN or infinity)";
    case BlobStatus::kNotMonotonic: return "grid speeds not strictly increasing";
    case BlobStatus::kOutOfRange: return "speed outside [0, 1000] m/s or |gain| > 1e6";
    case BlobStatus::kInvalidTable: return "speeds and gains do not form a valid table";
  }
  return "unknown status";
}

BlobResult encode_gain_table(std::span<const double> speeds_mps, std::span<const GainRow> gains,
                             const GainTableIdentity& identity, std::span<std::byte> out) noexcept {
  BlobResult r;
  if (speeds_mps.size() != gains.size()) {
    r.status = BlobStatus::kInvalidTable;
    return r;
  }
  const std::size_t n = speeds_mps.size();
  // Refuse to write what decode (and the firmware) would refuse to load.
  const GainTable::Status st = validate_gain_entries(
      n, [&](std::size_t i) { return speeds_mps[i]; }, [&](std::size_t i) { return gains[i]; }, &r.entry);
  if (st != GainTable::Status::kOk) {
    r.status = from_table_status(st);
    return r;
  }
  if (!period_ok(identity.period_s)) {
    r.status = BlobStatus::kBadPeriod;
    return r;
  }
  if (out.size() < gain_blob_size(n)) {
    r.status = BlobStatus::kBufferTooSmall;
    return r;
  }
  for (std::size_t i = 0; i < kGainBlobMagic.size(); ++i) out[i] = static_cast<std::byte>(kGainBlobMagic[i]);
  put_le(out, kOffVersion, kGainBlobVersion, 4);
  put_le(out, kOffCount, n, 4);
  put_le(out, kOffHash, identity.input_hash, 8);
  put_le(out, kOffPeriod, std::bit_cast<std::uint64_t>(identity.period_s), 8);
  for (std::size_t i = 0; i < n; ++i) {
    put_le(out, speed_offset(i), std::bit_cast<std::uint64_t>(speeds_mps[i]), 8);
    for (std::size_t c = 0; c < 4; ++c) put_le(out, gain_offset(n, i, c), std::bit_cast<std::uint64_t>(gains[i][c]), 8);
  }
  const std::size_t body = gain_blob_size(n) - 4;
  put_le(out, body, crc32(out.first(body)), 4);
  r.version = kGainBlobVersion;
  r.entries = static_cast<std::uint32_t>(n);
  r.input_hash = identity.input_hash;
  r.period_s = identity.period_s;
  return r;
}

BlobResult decode_gain_table(std::span<const std::byte> bytes, GainTable& table) noexcept {
  BlobResult r;
  auto fail = [&](BlobStatus s) {
    r.status = s;
    return r;
  };
  if (bytes.size() < kGainBlobHeaderBytes) return fail(BlobStatus::kTruncated);
  for (std::size_t i = 0; i < kGainBlobMagic.size(); ++i) {
    if (bytes[i] != static_cast<std::byte>(kGainBlobMagic[i])) return fail(BlobStatus::kBadMagic);
  }
  r.version = static_cast<std::uint32_t>(get_le(bytes, kOffVersion, 4));
  if (r.version != kGainBlobVersion) return fail(BlobStatus::kBadVersion);
  r.entries = static_cast<std::uint32_t>(get_le(bytes, kOffCount, 4));
  const std::size_t n = r.entries;
  if (n < 2 || n > kGainTableCapacity) return fail(BlobStatus::kBadEntryCount);
  if (bytes.size() < gain_blob_size(n)) return fail(BlobStatus::kTruncated);
  if (bytes.size() > gain_blob_size(n)) return fail(BlobStatus::kTrailingBytes);
  const std::size_t body = gain_blob_size(n) - 4;
  if (crc32(bytes.first(body)) != static_cast<std::uint32_t>(get_le(bytes, body, 4))) return fail(BlobStatus::kBadCrc);
  r.input_hash = get_le(bytes, kOffHash, 8);
  r.period_s = get_f64(bytes, kOffPeriod);
  if (!period_ok(r.period_s)) return fail(BlobStatus::kBadPeriod);

  const auto speed = [&](std::size_t i) { return get_f64(bytes, speed_offset(i)); };
  const auto row = [&](std::size_t i) {
    GainRow g{};
    for (std::size_t c = 0; c < 4; ++c) g[c] = get_f64(bytes, gain_offset(n, i, c));
    return g;
  };
  const GainTable::Status st = validate_gain_entries(n, speed, row, &r.entry);
  if (st != GainTable::Status::kOk) return fail(from_table_status(st));
  if (table.assign_entries(n, speed, row) != GainTable::Status::kOk) return fail(BlobStatus::kInvalidTable);
  table.set_identity(GainTableIdentity{r.input_hash, r.period_s});
  return r;
}

}  // namespace latctl::core
