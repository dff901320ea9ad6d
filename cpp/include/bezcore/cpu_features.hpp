// Run-time choice of the SIMD instruction set for the evaluation kernels, and threads.
#pragma once
#include <string>
#include <vector>

namespace bezcore {

enum class Isa { Scalar, SSE2, AVX2, AVX512 };

const char* isa_name(Isa isa);
// Instruction sets this build has kernels for and this CPU can run, best first.
std::vector<Isa> supported_isas();
// The one in use: the best supported, unless BEZCORE_SIMD names another (scalar, sse2, avx2,
// avx512) or set_isa() chose one. Asking for one the CPU lacks raises std::invalid_argument.
Isa active_isa();
void set_isa(const std::string& name);  // "" or "auto" goes back to the default

int default_threads();
void set_default_threads(int n);  // <= 0: back to OpenMP's default
// The threads a parallel region may use: `requested`, or default_threads() when it is <= 0.
// Every parallel region takes its count from here: in a process forked from one that had run
// threads it is 1, since OpenMP's threads do not survive fork() (the child would hang).
int usable_threads(int requested);

}  // namespace bezcore
