// Internal: what the evaluation dispatcher prepares once per call and hands to the per-ISA
// kernels (eval_kernels.inl), which each evaluate a range of patches.
#pragma once
#include <algorithm>
#include <atomic>
#include <vector>

#include "bezcore/evaluate.hpp"

namespace bezcore {

// Bernstein values (and derivatives) of degree n at the N parameters (s[j], r[j]) of one grid
// direction: j/(N-1) with r = (N-1-j)/(N-1) for a uniform grid (mirror-symmetric bit for bit),
// or given values with r = 1 - s (a product grid). lane[d][b*N + j] (points contiguous, for
// SIMD across points) and point[d][j*(n+1) + b].
struct GridBasis {
    int n = 0, N = 0;
    std::vector<double> s, r, lane[3], point[3];
    void build(int degree, int samples);              // uniform
    void build(int degree, const double* values, int count);  // given s
private:
    void fill();
};

double grid_s(int j, int N);  // j/(N-1)
double grid_r(int j, int N);  // (N-1-j)/(N-1)

struct EvalPlan {
    const EvalJob* job = nullptr;
    int need = 0;            // derivative order the kernels compute: max(derivatives, normals ? 1 : 0)
    GridBasis bu, bv;        // tensor grids
    std::atomic<long> bad_weight{-1};  // the lowest patch whose weight vanished at a sample point
};

// Records patch p as one whose weight vanished: the lowest such patch wins, so the error names
// the same patch whatever the thread count and the order of the blocks.
void report_bad_weight(std::atomic<long>& bad, long p);  // out of line (evaluate.cpp)

// The helpers below are `static`: each file, the per-instruction-set kernel files included, has
// its own copy, so a copy built with AVX-512 flags never serves another file (an inline function
// would be one copy for the whole program where the compiler does not inline it: -O0, -Os).

// Whether patch p still needs evaluating: no error yet, or one on a later patch (which a bad
// weight on p would replace).
static inline bool still_needed(const std::atomic<long>& bad, long p) {
    const long b = bad.load(std::memory_order_relaxed);
    return b < 0 || p < b;
}

constexpr int kChunk = 32;  // grid columns (or scattered points) per SIMD chunk

// Tensor grids split finer than by patches (when there are fewer patches than threads): unit
// u = p * grid_column_chunks + c is patch p's c-th chunk of kChunk grid columns.
static inline long grid_column_chunks(const EvalPlan& plan) { return (plan.bv.N + kChunk - 1) / kChunk; }

using KernelFn = void (*)(EvalPlan& plan, long p0, long p1);
// Tensor patches at scattered points: patches [p0, p1) at the points of blocks [b0, b1) of
// kPointBlock points each.
constexpr int kPointBlock = 512;
using PointsFn = void (*)(EvalPlan& plan, long p0, long p1, long b0, long b1);

// Triangular patches, grids and points alike, go in blocks of points whose bases (degrees d,
// d - 1 and d - 2, kLanes doubles a value) stay near 1 MiB: kPointBlock points, fewer at high
// degrees.
constexpr int kLanes = 8;  // points side by side in the triangle kernels
static inline long triangle_block_points(int d) {
    const long per_chunk = 8L * kLanes * 3 * (d + 1) * (d + 2) / 2;
    const long chunks = std::max<long>(1, std::min<long>(kPointBlock / kLanes, (1L << 20) / per_chunk));
    return chunks * kLanes;
}
static inline long triangle_blocks(const EvalJob& job) {
    const long count = job.grid > 0 ? static_cast<long>(job.grid) * (job.grid + 1) / 2 : job.nparams;
    const long block = triangle_block_points(job.degu);
    return (count + block - 1) / block;
}

#define BEZCORE_DECLARE_ISA(ns)                                  \
    namespace ns {                                               \
    void tensor_range(EvalPlan& plan, long p0, long p1);         \
    void triangle_range(EvalPlan& plan, long p0, long p1);       \
    void tensor_points(EvalPlan& plan, long p0, long p1, long b0, long b1); \
    void tensor_grid_units(EvalPlan& plan, long u0, long u1);    \
    void triangle_points(EvalPlan& plan, long p0, long p1, long b0, long b1); \
    }
BEZCORE_DECLARE_ISA(isa_scalar)
BEZCORE_DECLARE_ISA(isa_avx2)
BEZCORE_DECLARE_ISA(isa_avx512)
#undef BEZCORE_DECLARE_ISA

}  // namespace bezcore
