// The evaluation kernels built for the avx2 instruction set (flags set in CMakeLists.txt).
#define BEZCORE_ISA_NS isa_avx2
#include "eval_kernels.inl"
