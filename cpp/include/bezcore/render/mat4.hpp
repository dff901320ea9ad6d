// A 4x4 matrix in double, row-major, applied to column vectors: what the passes use to go
// between world, view, clip and light spaces. Python builds them (camera.py, lights.py).
#pragma once

#include "raster_setup.h"  // bz_mat4_apply, shared with the OpenCL G-buffer kernels

namespace bezcore::render {

struct Mat4 {
    double m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

    // M * (x, y, z, 1) into out[4]
    void apply(double x, double y, double z, double* out) const { bz_mat4_apply(m, x, y, z, out); }
    // the upper 3x3 applied to a direction
    void apply_dir(double x, double y, double z, double* out) const { bz_mat4_apply_dir(m, x, y, z, out); }
};

}  // namespace bezcore::render
