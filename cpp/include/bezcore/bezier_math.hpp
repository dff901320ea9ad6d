// The shared Bezier math (kernels/bezier_math.h) instantiated for the C++ core, once per precision:
// bezcore::f64::bernstein(...), bezcore::f32::bernstein(...), and so on.
#pragma once
#include <cmath>

namespace bezcore {
namespace f64 {
using std::sqrt;
#define BZ_REAL double
#define BZ_NS(name) name
#include "bezier_math.h"
#undef BZ_NS
#undef BZ_REAL
}  // namespace f64
namespace f32 {
using std::sqrt;
#define BZ_REAL float
#define BZ_NS(name) name
#include "bezier_math.h"
#undef BZ_NS
#undef BZ_REAL
}  // namespace f32
}  // namespace bezcore
