// Binary gain table: CRC-32 against its published check value, the byte layout read back field by field, the
// round trip (identity included), and every corruption class rejected with the table left as it was: a version 1
// file (no period) among them.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <limits>
#include <memory>
#include <string_view>
#include <vector>

#include "latctl/core/crc32.hpp"
#include "latctl/core/gain_table_blob.hpp"

namespace latctl::core {
namespace {

std::span<const std::byte> bytes_of(std::string_view s) {
  return {reinterpret_cast<const std::byte*>(s.data()), s.size()};
}

TEST(Crc32, MatchesTheStandardCheckValue) {
  // CRC-32/ISO-HDLC (zlib, PNG, Ethernet) of "123456789" is 0xCBF43926 by definition of the catalogue entry.
  EXPECT_EQ(crc32(bytes_of("123456789")), 0xCBF43926u);
  EXPECT_EQ(crc32(bytes_of("")), 0x00000000u);
  // zlib.crc32(b"The quick brown fox jumps over the lazy dog") == 0x414FA339
  EXPECT_EQ(crc32(bytes_of("The quick brown fox jumps over the lazy dog")), 0x414FA339u);
}

std::uint64_t read_le(const std::vector<std::byte>& b, std::size_t off, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(b[off + static_cast<std::size_t>(i)]) << (8 * i);
  return v;
}
void write_le(std::vector<std::byte>& b, std::size_t off, std::uint64_t v, int n) {
  for (int i = 0; i < n; ++i) b[off + static_cast<std::size_t>(i)] = static_cast<std::byte>((v >> (8 * i)) & 0xFF);
}

struct Blob : ::testing::Test {
  static constexpr std::uint64_t kHash = 0x0123456789ABCDEFull;
  static constexpr double kPeriod = 0.01;
  static constexpr GainTableIdentity kId{kHash, kPeriod};
  std::vector<double> speeds{1.0, 2.0, 3.5, 5.0};
  std::vector<GainRow> rows{
      {0.3, 0.01, 1.0, 0.02}, {0.29, 0.03, 1.1, 0.04}, {0.28, 0.07, 1.3, 0.08}, {0.27, 0.09, 1.4, 0.09}};
  std::vector<std::byte> blob;
  std::unique_ptr<GainTable> table = std::make_unique<GainTable>();
  std::vector<double> old_speeds{0.0, 100.0};
  std::vector<GainRow> old_rows{{9.0, 9.0, 9.0, 9.0}, {8.0, 8.0, 8.0, 8.0}};

  void SetUp() override {
    blob.resize(gain_blob_size(speeds.size()));
    ASSERT_TRUE(encode_gain_table(speeds, rows, kId, blob).ok());
    ASSERT_EQ(table->assign(old_speeds, old_rows), GainTable::Status::kOk);
    table->set_identity({42, 0.5});
  }
  std::size_t speed_off(std::size_t i) const { return 32 + 8 * i; }
  std::size_t gain_off(std::size_t i, std::size_t c) const { return 32 + 8 * speeds.size() + 32 * i + 8 * c; }
  void put_double(std::size_t off, double v) { write_le(blob, off, std::bit_cast<std::uint64_t>(v), 8); }
  // Re-seal after an edit, so that the check under test (not the CRC) is what rejects the file.
  void reseal() {
    const std::size_t body = blob.size() - 4;
    write_le(blob, body, crc32(std::span<const std::byte>(blob).first(body)), 4);
  }
  void expect_rejected(BlobStatus expected) {
    const BlobResult r = decode_gain_table(blob, *table);
    EXPECT_EQ(r.status, expected) << to_string(r.status);
    ASSERT_EQ(table->size(), 2u);
    EXPECT_EQ(table->speed(0), 0.0);
    EXPECT_EQ(table->row(1), old_rows[1]);
    EXPECT_EQ(table->identity().input_hash, 42u);
    EXPECT_EQ(table->identity().period_s, 0.5);
  }
};

TEST_F(Blob, LayoutIsTheDocumentedOne) {
  ASSERT_EQ(blob.size(), 32u + 40u * 4u + 4u);
  EXPECT_EQ(std::memcmp(blob.data(), "LATCTLGT", 8), 0);
  EXPECT_EQ(read_le(blob, 8, 4), 2u);
  EXPECT_EQ(read_le(blob, 12, 4), 4u);
  EXPECT_EQ(read_le(blob, 16, 8), kHash);
  EXPECT_EQ(std::bit_cast<double>(read_le(blob, 24, 8)), kPeriod);
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    EXPECT_EQ(std::bit_cast<double>(read_le(blob, speed_off(i), 8)), speeds[i]);
    for (std::size_t c = 0; c < 4; ++c) EXPECT_EQ(std::bit_cast<double>(read_le(blob, gain_off(i, c), 8)), rows[i][c]);
  }
  const std::size_t body = blob.size() - 4;
  EXPECT_EQ(read_le(blob, body, 4), crc32(std::span<const std::byte>(blob).first(body)));
}

TEST_F(Blob, RoundTripsBitExactly) {
  const BlobResult r = decode_gain_table(blob, *table);
  ASSERT_TRUE(r.ok()) << to_string(r.status);
  EXPECT_EQ(r.input_hash, kHash);
  EXPECT_EQ(r.period_s, kPeriod);
  EXPECT_EQ(r.version, kGainBlobVersion);
  EXPECT_EQ(r.entries, 4u);
  EXPECT_EQ(table->identity().input_hash, kHash);
  EXPECT_EQ(table->identity().period_s, kPeriod);
  ASSERT_EQ(table->size(), speeds.size());
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    EXPECT_EQ(table->speed(i), speeds[i]);
    EXPECT_EQ(table->row(i), rows[i]);
  }
}

TEST_F(Blob, RejectsBadMagic) {
  blob[0] = std::byte{'X'};
  expect_rejected(BlobStatus::kBadMagic);
}

TEST_F(Blob, RejectsAnotherFormatVersion) {
  write_le(blob, 8, 3, 4);
  reseal();
  const BlobResult r = decode_gain_table(blob, *table);
  EXPECT_EQ(r.version, 3u);
  expect_rejected(BlobStatus::kBadVersion);
}

// A version 1 file as the previous format wrote it (24-byte header without the period), with a valid CRC: refused
// for its version, whatever else it holds.
TEST_F(Blob, RejectsAVersionOneFile) {
  std::vector<std::byte> v1(24 + 40 * speeds.size() + 4);
  std::memcpy(v1.data(), "LATCTLGT", 8);
  write_le(v1, 8, 1, 4);
  write_le(v1, 12, speeds.size(), 4);
  write_le(v1, 16, kHash, 8);
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    write_le(v1, 24 + 8 * i, std::bit_cast<std::uint64_t>(speeds[i]), 8);
    for (std::size_t c = 0; c < 4; ++c) {
      write_le(v1, 24 + 8 * speeds.size() + 32 * i + 8 * c, std::bit_cast<std::uint64_t>(rows[i][c]), 8);
    }
  }
  const std::size_t body = v1.size() - 4;
  write_le(v1, body, crc32(std::span<const std::byte>(v1).first(body)), 4);
  blob = v1;
  const BlobResult r = decode_gain_table(blob, *table);
  EXPECT_EQ(r.version, 1u);
  expect_rejected(BlobStatus::kBadVersion);
}

TEST_F(Blob, RejectsAPeriodThatNoLoopHas) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double p : {0.0, -0.01, 1.5, nan, inf}) {
    SetUp();
    put_double(24, p);
    reseal();
    expect_rejected(BlobStatus::kBadPeriod);
  }
  SetUp();
  put_double(24, 1.0);  // the largest one accepted
  reseal();
  EXPECT_TRUE(decode_gain_table(blob, *table).ok());
}

TEST_F(Blob, RejectsABadCrc) {
  // One flipped bit anywhere in the body, in the CRC itself too.
  // (Bytes 8..15 are excluded: the version and count checks come first for them.)
  for (std::size_t off : {std::size_t{17}, std::size_t{23}, std::size_t{25}, std::size_t{31}, speed_off(2),
                          gain_off(3, 3) + 7, blob.size() - 1}) {
    SetUp();
    blob[off] ^= std::byte{0x10};
    expect_rejected(BlobStatus::kBadCrc);
  }
}

TEST_F(Blob, RejectsEveryTruncation) {
  const auto full = blob;
  for (std::size_t n = 0; n < full.size(); ++n) {
    blob.assign(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
    const BlobResult r = decode_gain_table(blob, *table);
    EXPECT_EQ(r.status, BlobStatus::kTruncated) << "length " << n;
  }
  expect_rejected(BlobStatus::kTruncated);
}

TEST_F(Blob, RejectsTrailingBytes) {
  blob.push_back(std::byte{0});
  expect_rejected(BlobStatus::kTrailingBytes);
}

TEST_F(Blob, RejectsImpossibleEntryCounts) {
  for (std::uint64_t n : {0ull, 1ull, 1025ull, 0xFFFFFFFFull}) {
    SetUp();
    write_le(blob, 12, n, 4);
    reseal();
    expect_rejected(BlobStatus::kBadEntryCount);
  }
}

TEST_F(Blob, RejectsNaNAndInfinityEvenWithAValidCrc) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  put_double(gain_off(2, 1), nan);
  reseal();
  expect_rejected(BlobStatus::kNonFinite);
  EXPECT_EQ(decode_gain_table(blob, *table).entry, 2u);
  SetUp();
  put_double(speed_off(1), nan);
  reseal();
  expect_rejected(BlobStatus::kNonFinite);
  SetUp();
  put_double(gain_off(0, 3), -inf);
  reseal();
  expect_rejected(BlobStatus::kNonFinite);
}

TEST_F(Blob, RejectsANonMonotonicGrid) {
  put_double(speed_off(2), 1.5);  // 1, 2, 1.5, 5
  reseal();
  expect_rejected(BlobStatus::kNotMonotonic);
  EXPECT_EQ(decode_gain_table(blob, *table).entry, 2u);
}

TEST_F(Blob, RejectsImplausibleGains) {
  put_double(gain_off(1, 0), 2e6);
  reseal();
  expect_rejected(BlobStatus::kOutOfRange);
}

TEST_F(Blob, EncoderRefusesWhatTheDecoderWouldReject) {
  auto bad = speeds;
  bad[3] = bad[2];
  EXPECT_EQ(encode_gain_table(bad, rows, kId, blob).status, BlobStatus::kNotMonotonic);
  std::vector<std::byte> small(blob.size() - 1);
  EXPECT_EQ(encode_gain_table(speeds, rows, kId, small).status, BlobStatus::kBufferTooSmall);
  std::vector<GainRow> short_rows(rows.begin(), rows.end() - 1);
  EXPECT_EQ(encode_gain_table(speeds, short_rows, kId, blob).status, BlobStatus::kInvalidTable);
  EXPECT_EQ(encode_gain_table(speeds, rows, GainTableIdentity{kHash, 0.0}, blob).status, BlobStatus::kBadPeriod);
}

}  // namespace
}  // namespace latctl::core
