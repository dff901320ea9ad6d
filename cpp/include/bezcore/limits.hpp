// Explicit limits on what the loaders accept; documented in docs/LIMITS.md and configurable
// from Python (bezcore.load(..., max_degree=, max_file_bytes=, max_values=)).
#pragma once
#include <cstdint>
#include <functional>

namespace bezcore {

struct LoadLimits {
    int max_degree = 64;                          // per direction, for every patch kind
    std::int64_t max_file_bytes = 1LL << 30;      // 1 GiB of text
    std::int64_t max_values = 1LL << 28;          // numbers stored for the whole scene (2 GiB as float64)
    // Asked when a signal interrupts a read (a slow pipe): true ends the load with
    // LoadInterrupted, false reads on (Python: its handlers run, and one that raises ends it).
    std::function<bool()> interrupted;
};

// A load ended by `interrupted` (the caller has the reason, e.g. a pending KeyboardInterrupt).
struct LoadInterrupted {};

// Degrees the evaluators accept (private scratch arrays in the kernels are sized by it).
constexpr int kMaxEvalDegree = 64;

// Threads a call may ask for (python/bezcore/arguments.py MAX_THREADS): OpenMP ends the process
// when it cannot make them (50,000 did), so larger counts are refused before they reach it.
constexpr int kMaxThreads = 1024;

}  // namespace bezcore
