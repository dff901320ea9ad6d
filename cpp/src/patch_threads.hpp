// Internal: runs patches (or other independent units, such as blocks of points) on threads.
// for_patch_blocks gives each thread one contiguous, equal range, a static split, so where each
// patch is computed never depends on timing; for_each_patch hands out patches one at a time.
// Either way results are identical for any thread count, since patches are independent.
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

// Runs fn(p) for every patch, each thread taking the next patch when it is done with one: for
// work whose cost varies from patch to patch (adaptive tessellation) and whose results go to
// each patch's own slot, so that which thread computes a patch cannot change them.
template <typename Fn>
void for_each_patch(long patches, int threads, Fn fn) {
    if (threads <= 1 || patches <= 1) {
        for (long p = 0; p < patches; ++p) fn(p);
        return;
    }
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (long p = 0; p < patches; ++p) fn(p);
}

}  // namespace bezcore
