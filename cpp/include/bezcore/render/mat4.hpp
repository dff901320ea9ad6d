// A 4x4 matrix in double, row-major, applied to column vectors: what the passes use to go
// between world, view, clip and light spaces. Python builds them (camera.py, lights.py).
#pragma once

namespace bezcore::render {

struct Mat4 {
    double m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

    // M * (x, y, z, 1) into out[4]
    void apply(double x, double y, double z, double* out) const {
        for (int r = 0; r < 4; ++r) out[r] = m[4 * r] * x + m[4 * r + 1] * y + m[4 * r + 2] * z + m[4 * r + 3];
    }
    // the upper 3x3 applied to a direction
    void apply_dir(double x, double y, double z, double* out) const {
        for (int r = 0; r < 3; ++r) out[r] = m[4 * r] * x + m[4 * r + 1] * y + m[4 * r + 2] * z;
    }
};

}  // namespace bezcore::render
