// FNV-1a 64 (Fowler/Noll/Vo), the project's one content hash: the gain table's input hash
// (config::gain_input_hash, docs/gain-table.md) and the DBC bytes a generated codec header came from
// (`latctl dbc codegen`, kSourceHash). Both values are stored in files and generated code, so the function must
// never change: tests pin it to the published FNV test vectors.
#pragma once

#include <cstdint>
#include <string_view>

namespace latctl::hash {

inline constexpr std::uint64_t kFnv1a64OffsetBasis = 0xcbf29ce484222325ULL;
inline constexpr std::uint64_t kFnv1a64Prime = 0x100000001b3ULL;

// FNV-1a 64 of the bytes of `bytes`: per byte, xor it in, then multiply by the prime (mod 2^64).
[[nodiscard]] constexpr std::uint64_t fnv1a64(std::string_view bytes) noexcept {
  std::uint64_t h = kFnv1a64OffsetBasis;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= kFnv1a64Prime;
  }
  return h;
}

}  // namespace latctl::hash
