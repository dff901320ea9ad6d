// The physical limit the evaluation benchmark is compared against: plain parallel stores.
#pragma once
#include <cstddef>

namespace bezcore {

// Writes `value` into every float of buf[0..count) on `threads` threads, in the same
// contiguous static blocks the evaluators use.
void parallel_fill(float* buf, std::size_t count, float value, int threads);

}  // namespace bezcore
