// The evaluation kernels built for the scalar instruction set (flags set in CMakeLists.txt).
#define BEZCORE_ISA_NS isa_scalar
#include "eval_kernels.inl"
