// Triangular nets cut into sub-triangles (triangle_split.hpp).
#include "triangle_split.hpp"

#include <algorithm>
#include <stdexcept>

#include "bezcore/bezier_math.hpp"
#include "net_split.hpp"
#include "stitch.hpp"

namespace bezcore::tess {

std::vector<SubTriangle> triangle_lattice(int k) {
    std::vector<SubTriangle> out;
    out.reserve(static_cast<std::size_t>(k) * k);
    for (int b = 0; b < k; ++b)
        for (int a = 0; a + b < k; ++a) {
            out.push_back({{{a, b}, {a + 1, b}, {a, b + 1}}});
            if (a + b < k - 1) out.push_back({{{a + 1, b}, {a + 1, b + 1}, {a, b + 1}}});
        }
    return out;
}

int patch_side_of(const SubTriangle& t, int r, int k, int* piece) {
    const int* a = t.corner[kTriangleSide[r][0]];
    const int* b = t.corner[kTriangleSide[r][1]];
    int side = -1;
    if (a[1] == 0 && b[1] == 0) side = 0;                      // w = 0, along s
    else if (a[0] + a[1] == k && b[0] + b[1] == k) side = 1;   // u = 0, along t
    else if (a[0] == 0 && b[0] == 0) side = 2;                 // v = 0, along t
    if (side >= 0 && piece) *piece = side == 0 ? std::min(a[0], b[0]) : std::min(a[1], b[1]);
    return side;
}

namespace {

// A homogeneous point: what the de Casteljau steps work on (any net padded to four doubles).
struct Point4 {
    double h[4];
};

// One de Casteljau step of a triangular net of degree deg at barycentric point r: the net of
// degree deg - 1 whose points are r's combination of each point and its two neighbours.
void casteljau_step(const Point4* cur, int deg, const double* r, Point4* next) {
    for (int kk = 0; kk <= deg - 1; ++kk)
        for (int jj = 0; jj + kk <= deg - 1; ++jj) {
            const Point4& p0 = cur[f64::tri_index(jj, kk, deg)];
            const Point4& p1 = cur[f64::tri_index(jj + 1, kk, deg)];
            const Point4& p2 = cur[f64::tri_index(jj, kk + 1, deg)];
            Point4& q = next[f64::tri_index(jj, kk, deg - 1)];
            for (int e = 0; e < 4; ++e) q.h[e] = f64::tri_lerp(p0.h[e], p1.h[e], p2.h[e], r[0], r[1], r[2]);
        }
}

// One patch cut into its sub-triangles.
class PatchCutter {
public:
    PatchCutter(const double* net, int d, int dim, int k) : d_(d), dim_(dim), k_(k), net_((d + 1) * (d + 2) / 2) {
        for (std::size_t i = 0; i < net_.size(); ++i)
            for (int e = 0; e < 4; ++e) net_[i].h[e] = e < dim ? net[i * dim + e] : 0.0;
        // the patch's sides (side_indices' order) halved into k pieces each
        const int row = (d + 1) * dim;
        for (int r = 0; r < 3; ++r) {
            std::vector<double> pieces(row), next;
            for (int q = 0; q <= d; ++q) {
                const int i = side_index(r, q);
                std::copy(net + i * dim, net + (i + 1) * dim, pieces.begin() + q * dim);
            }
            for (int count = 1; count < k; count *= 2) {
                next.assign(static_cast<std::size_t>(2 * count) * row, 0.0);
                for (int i = 0; i < count; ++i)
                    halve_curve(pieces.data() + i * row, d, dim, dim, next.data() + 2 * i * row,
                                next.data() + (2 * i + 1) * row);
                pieces.swap(next);
            }
            sides_[r] = std::move(pieces);
        }
    }

    // Sub-triangle t's net into out ((d + 1)(d + 2) / 2 points of dim doubles).
    void cut(const SubTriangle& t, double* out) {
        const int d = d_, dim = dim_;
        double corner[3][3];
        for (int c = 0; c < 3; ++c) barycentric(t.corner[c], corner[c]);
        sub_net_.resize(net_.size());
        sub_triangle_net(net_[0].h, d, corner[0], corner[1], corner[2], sub_net_[0].h);
        for (std::size_t i = 0; i < net_.size(); ++i) std::copy(sub_net_[i].h, sub_net_[i].h + dim, out + i * dim);
        std::vector<double> row((d + 1) * dim);
        for (int r = 0; r < 3; ++r) {
            side_row(t, r, row.data());
            for (int q = 0; q <= d; ++q) {
                const int i = side_index(r, q);
                std::copy(row.begin() + q * dim, row.begin() + (q + 1) * dim, out + i * dim);
            }
        }
    }

private:
    // Point q of side r in tri_index order (patch_sides.cpp's order).
    int side_index(int r, int q) const {
        return r == 0 ? f64::tri_index(q, 0, d_) : r == 1 ? f64::tri_index(d_ - q, q, d_) : f64::tri_index(0, q, d_);
    }

    void barycentric(const int p[2], double* out) const {
        out[0] = static_cast<double>(k_ - p[0] - p[1]) / k_;
        out[1] = static_cast<double>(p[0]) / k_;
        out[2] = static_cast<double>(p[1]) / k_;
    }

    // The curve of the patch along the lattice edge from lo to hi (lattice points): point q is
    // the blossom at lo^(d - q) hi^q, the net stepped d - q times at lo, then q times at hi (the
    // steps at lo shared). Every point but its ends; `row` holds d + 1 points of dim doubles.
    void edge_curve(const int lo[2], const int hi[2], double* row, bool forward) {
        const int d = d_, dim = dim_;
        double a[3], b[3];
        barycentric(lo, a);
        barycentric(hi, b);
        by_a_ = net_;
        for (int i = 1; i < d; ++i) {  // (the ends, i = 0 and d, are the lattice points' own values)
            step(by_a_, d - i + 1, a);
            const int q = d - i;  // steps at hi
            by_b_.assign(by_a_.begin(), by_a_.begin() + (q + 1) * (q + 2) / 2);
            for (int s = 0; s < q; ++s) step(by_b_, q - s, b);
            std::copy(by_b_[0].h, by_b_[0].h + dim, row + (forward ? q : d - q) * dim);
        }
    }

    // net (of degree deg) stepped once at r, in place.
    void step(std::vector<Point4>& net, int deg, const double* r) {
        scratch_.resize(net.size());
        casteljau_step(net.data(), deg, r, scratch_.data());
        std::copy(scratch_.begin(), scratch_.begin() + deg * (deg + 1) / 2, net.begin());
    }

    // The patch's point at lattice point p: on a side of the patch, that side's pieces' end;
    // inside, its blossom at p^d (the net stepped d times at p: the same bits for every
    // sub-triangle at p).
    void vertex(const int p[2], double* out) {
        const int k = k_, d = d_, dim = dim_, row = (d + 1) * dim;
        auto end_of = [&](int r, int pos) {
            const double* src = pos < k ? sides_[r].data() + pos * row : sides_[r].data() + (k - 1) * row + d * dim;
            std::copy(src, src + dim, out);
        };
        if (p[1] == 0) return end_of(0, p[0]);
        if (p[0] + p[1] == k) return end_of(1, p[1]);
        if (p[0] == 0) return end_of(2, p[1]);
        double at[3];
        barycentric(p, at);
        by_a_ = net_;
        for (int deg = d; deg > 0; --deg) step(by_a_, deg, at);
        std::copy(by_a_[0].h, by_a_[0].h + dim, out);
    }

    // Side r of sub-triangle t, from its corner kTriangleSide[r][0] to [1]: on a patch side,
    // that side's piece; between sub-triangles, the patch's curve along the lattice edge in one
    // direction (the lesser corner first, so both sub-triangles on it get the same bits) with
    // the lattice points' own values at its ends.
    void side_row(const SubTriangle& t, int r, double* row) {
        const int d = d_, dim = dim_;
        int piece = 0;
        const int side = patch_side_of(t, r, k_, &piece);
        if (side >= 0) {
            const double* src = sides_[side].data() + piece * (d + 1) * dim;
            std::copy(src, src + (d + 1) * dim, row);
            return;
        }
        const int* a = t.corner[kTriangleSide[r][0]];
        const int* b = t.corner[kTriangleSide[r][1]];
        const bool forward = a[0] < b[0] || (a[0] == b[0] && a[1] < b[1]);
        const int* lo = forward ? a : b;
        const int* hi = forward ? b : a;
        edge_curve(lo, hi, row, forward);
        vertex(lo, row + (forward ? 0 : d) * dim);
        vertex(hi, row + (forward ? d : 0) * dim);
    }

    int d_, dim_, k_;
    std::vector<Point4> net_, sub_net_, by_a_, by_b_, scratch_;
    std::vector<double> sides_[3];
};

}  // namespace

std::vector<double> split_triangle_nets(const double* ctrl, long P, int d, int dim, int k) {
    if (k < 1 || k > 64 || (k & (k - 1)) != 0) throw std::invalid_argument("split must be a power of two from 1 to 64");
    if (dim < 1 || dim > 4) throw std::invalid_argument("split_triangle_nets takes points of 1 to 4 coordinates");
    const long npts = static_cast<long>(d + 1) * (d + 2) / 2, kk = static_cast<long>(k) * k;
    std::vector<double> out(static_cast<std::size_t>(P * kk * npts * dim));
    const std::vector<SubTriangle> lattice = triangle_lattice(k);
    for (long p = 0; p < P; ++p) {
        PatchCutter cutter(ctrl + p * npts * dim, d, dim, k);
        for (long i = 0; i < kk; ++i) cutter.cut(lattice[i], out.data() + (p * kk + i) * npts * dim);
    }
    return out;
}

void sub_triangle_net(const double* net, int d, const double* a, const double* b, const double* c, double* out) {
    static_assert(sizeof(Point4) == 4 * sizeof(double), "Point4 is four doubles");
    const std::size_t count = static_cast<std::size_t>(d + 1) * (d + 2) / 2;
    const Point4* in = reinterpret_cast<const Point4*>(net);
    Point4* result = reinterpret_cast<Point4*>(out);
    std::vector<Point4> by_a(in, in + count), by_a_next(count), by_b(count), by_b_next(count), by_c(count),
        by_c_next(count);
    for (int i = 0; i <= d; ++i) {
        if (i > 0) {
            casteljau_step(by_a.data(), d - i + 1, a, by_a_next.data());
            by_a.swap(by_a_next);
        }
        std::copy(by_a.begin(), by_a.begin() + (d - i + 1) * (d - i + 2) / 2, by_b.begin());
        for (int j = 0; i + j <= d; ++j) {
            if (j > 0) {
                casteljau_step(by_b.data(), d - i - j + 1, b, by_b_next.data());
                by_b.swap(by_b_next);
            }
            const int k = d - i - j;
            std::copy(by_b.begin(), by_b.begin() + (k + 1) * (k + 2) / 2, by_c.begin());
            for (int step = 0; step < k; ++step) {
                casteljau_step(by_c.data(), k - step, c, by_c_next.data());
                by_c.swap(by_c_next);
            }
            result[f64::tri_index(j, k, d)] = by_c[0];
        }
    }
}

}  // namespace bezcore::tess
