// The alternative evaluation methods (kernels/eval_methods.h) instantiated for the C++ core,
// once per working precision: bezcore::f64::dc_curve(...), bezcore::f32::comp_tensor(...), ...
#pragma once
#include "bezcore/bezier_math.hpp"

namespace bezcore {
namespace f64 {
#define BZ_REAL double
#define BZ_NS(name) name
#include "eval_methods.h"
#undef BZ_NS
#undef BZ_REAL
}  // namespace f64
namespace f32 {
#define BZ_REAL float
#define BZ_NS(name) name
#include "eval_methods.h"
#undef BZ_NS
#undef BZ_REAL
}  // namespace f32
}  // namespace bezcore
