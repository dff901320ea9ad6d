// The per-sample math of the standard-form reparametrisation (kernels/standard_form.h), shared
// with the OpenCL kernels, instantiated in double for the C++ core: bezcore::f64::sf_map(...).
#pragma once
#include "bezcore/bezier_math.hpp"

namespace bezcore {
namespace f64 {
#define BZ_REAL double
#define BZ_NS(name) name
#include "standard_form.h"
#undef BZ_NS
#undef BZ_REAL
}  // namespace f64
}  // namespace bezcore
