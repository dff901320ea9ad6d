#include "bezcore/cpu_features.hpp"

#include <atomic>
#include <cstdlib>
#include <mutex>
#include <stdexcept>

#ifdef _OPENMP
#include <omp.h>
#endif
#if defined(__unix__) || defined(__APPLE__)
#include <pthread.h>
#endif

namespace bezcore {
namespace {
std::mutex g_mutex;
bool g_isa_forced = false;
Isa g_isa = Isa::Scalar;
int g_threads = 0;
// Whether a parallel region with more than one thread has been asked for, and whether this
// process is a fork of one where it had: GNU OpenMP's thread pool does not survive fork(), and a
// parallel region in the child waits for the parent's threads forever (multiprocessing's
// default start method on Linux forks).
std::atomic<bool> g_threads_started{false}, g_forked_after_threads{false};
#if defined(__unix__) || defined(__APPLE__)
const int g_atfork = pthread_atfork(nullptr, nullptr, [] { g_forked_after_threads = g_threads_started.load(); });
#endif

bool cpu_has(Isa isa) {
#if defined(__x86_64__) && defined(BEZCORE_X86_KERNELS)
    __builtin_cpu_init();
    switch (isa) {
        case Isa::Scalar: return true;
        case Isa::SSE2: return false;  // no separate SSE2 kernels: scalar covers such CPUs
        case Isa::AVX2: return __builtin_cpu_supports("avx2");
        case Isa::AVX512:
            return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
                   __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw");
    }
    return false;
#else
    return isa == Isa::Scalar;
#endif
}

Isa parse_isa(const std::string& name) {
    if (name == "scalar") return Isa::Scalar;
    if (name == "avx2") return Isa::AVX2;
    if (name == "avx512") return Isa::AVX512;
    throw std::invalid_argument("unknown SIMD instruction set '" + name +
                                "' (expected scalar, avx2, avx512 or auto)");
}
}  // namespace

const char* isa_name(Isa isa) {
    switch (isa) {
        case Isa::Scalar: return "scalar";
        case Isa::SSE2: return "sse2";
        case Isa::AVX2: return "avx2";
        case Isa::AVX512: return "avx512";
    }
    return "?";
}

std::vector<Isa> supported_isas() {
    std::vector<Isa> out;
    for (Isa i : {Isa::AVX512, Isa::AVX2, Isa::Scalar})
        if (cpu_has(i)) out.push_back(i);
    return out;
}

static Isa choose(const std::string& name) {
    if (name.empty() || name == "auto") return supported_isas().front();
    Isa isa = parse_isa(name);
    if (!cpu_has(isa))
        throw std::invalid_argument(std::string("this CPU (or build) cannot run the ") + isa_name(isa) +
                                    " kernels");
    return isa;
}

Isa active_isa() {
    std::lock_guard<std::mutex> lock(g_mutex);
    if (!g_isa_forced) {
        const char* env = std::getenv("BEZCORE_SIMD");
        g_isa = choose(env ? env : "");
        g_isa_forced = true;
    }
    return g_isa;
}

void set_isa(const std::string& name) {
    Isa isa = choose(name);
    std::lock_guard<std::mutex> lock(g_mutex);
    g_isa = isa;
    g_isa_forced = true;
}

int default_threads() {
    if (g_forked_after_threads) return 1;
    std::lock_guard<std::mutex> lock(g_mutex);
    if (g_threads > 0) return g_threads;
#ifdef _OPENMP
    return omp_get_max_threads();
#else
    return 1;
#endif
}

int usable_threads(int requested) {
    if (g_forked_after_threads) return 1;
    const int n = requested > 0 ? requested : default_threads();
    if (n > 1) g_threads_started = true;
    return n;
}

void set_default_threads(int n) {
    std::lock_guard<std::mutex> lock(g_mutex);
    g_threads = n > 0 ? n : 0;
}

}  // namespace bezcore
