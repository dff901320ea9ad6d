// Internal: runs fn(p0, p1) over contiguous, equal ranges of patches (or of other independent
// units, such as blocks of points), one per thread. The split
// is static, so where each patch is computed never depends on timing (results are identical
// for any thread count since patches are independent).
#pragma once

#ifdef _OPENMP
#include <omp.h>
#endif

namespace bezcore {

template <typename Fn>
void for_patch_blocks(long patches, int threads, Fn fn) {
    if (threads <= 1 || patches <= 1) {
        if (patches > 0) fn(0L, patches);
        return;
    }
#pragma omp parallel num_threads(threads)
    {
#ifdef _OPENMP
        const int t = omp_get_thread_num(), T = omp_get_num_threads();
#else
        const int t = 0, T = 1;
#endif
        const long p0 = patches * t / T, p1 = patches * (t + 1) / T;
        if (p1 > p0) fn(p0, p1);
    }
}

}  // namespace bezcore
