// The evaluation kernels built for the avx512 instruction set (flags set in CMakeLists.txt).
#define BEZCORE_ISA_NS isa_avx512
#include "eval_kernels.inl"
