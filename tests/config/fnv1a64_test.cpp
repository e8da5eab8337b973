// FNV-1a 64 against the published FNV test vectors (Fowler/Noll/Vo, the FNV-1a 64-bit column of the reference
// test suite): the gain tables and the generated codec header store this hash, so its value must never move.
#include <gtest/gtest.h>

#include <string>

#include "latctl/hash/fnv1a64.hpp"

namespace latctl::hash {
namespace {

TEST(Fnv1a64, MatchesThePublishedTestVectors) {
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ULL);  // the offset basis: nothing hashed
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ULL);
}

TEST(Fnv1a64, HashesBytesAboveSevenBitsUnsigned) {
  // A byte >= 0x80 is xored in as 0..255, not sign-extended: one step by hand from the offset basis,
  // (0xcbf29ce484222325 ^ 0xff) * 0x100000001b3 mod 2^64.
  const std::string byte(1, static_cast<char>(0xff));
  EXPECT_EQ(fnv1a64(byte), (0xcbf29ce484222325ULL ^ 0xffULL) * 0x100000001b3ULL);
  EXPECT_NE(fnv1a64(byte), (0xcbf29ce484222325ULL ^ 0xffffffffffffffffULL) * 0x100000001b3ULL);
}

TEST(Fnv1a64, IsAConstantExpression) {
  static_assert(fnv1a64("a") == 0xaf63dc4c8601ec8cULL);
  SUCCEED();
}

}  // namespace
}  // namespace latctl::hash
