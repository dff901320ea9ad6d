#include "bezcore/scene_data.hpp"

namespace bezcore {

bool is_triangular(PatchKind kind) {
    return kind == PatchKind::Triangle || kind == PatchKind::PNTriangle;
}

static long points_for(bool triangular, int du, int dv) {
    return triangular ? static_cast<long>(du + 1) * (du + 2) / 2
                      : static_cast<long>(du + 1) * (dv + 1);
}

long PatchBucket::points_per_patch() const { return points_for(is_triangular(kind), degu, degv); }

long PatchBucket::normals_per_patch() const {
    if (kind != PatchKind::PNTriangle && kind != PatchKind::PNQuad) return 0;
    return points_for(is_triangular(kind), ndegu, ndegv);
}

}  // namespace bezcore
