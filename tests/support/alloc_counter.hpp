// Test-only allocation counter. Linking alloc_counter.cpp into a test binary replaces malloc, calloc, realloc and
// every global operator new with counting versions (under AddressSanitizer, whose allocator must own malloc, the
// sanitizer's allocator hooks count instead), so a test can assert that a stretch of code allocated nothing.
// One binary per counting test: the replacement is global.
#pragma once

#include <cstddef>

namespace latctl::test {

// Allocations (of any kind) since the binary started.
[[nodiscard]] std::size_t allocation_count() noexcept;

}  // namespace latctl::test
