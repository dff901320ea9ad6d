#include "bezcore/store_rate.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace bezcore {

void parallel_fill(float* buf, std::size_t count, float value, int threads) {
    if (threads < 1) threads = 1;
#pragma omp parallel num_threads(threads)
    {
#ifdef _OPENMP
        const std::size_t t = omp_get_thread_num(), T = omp_get_num_threads();
#else
        const std::size_t t = 0, T = 1;
#endif
        const std::size_t b = count * t / T, e = count * (t + 1) / T;
#pragma omp simd
        for (std::size_t i = b; i < e; ++i) buf[i] = value;
    }
}

}  // namespace bezcore
