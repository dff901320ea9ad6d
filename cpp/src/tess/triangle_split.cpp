// Triangular nets cut into sub-triangles (triangle_split.hpp).
#include "triangle_split.hpp"

#include <algorithm>
#include <array>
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

// The patch's blossom at d points (barycentric triples) by de Casteljau, one argument per step:
// each step is tri_lerp, as evaluation's.
void blossom(const double* net, int d, int dim, const std::array<double, 3>* args, double* out, std::vector<double>& work) {
    const int npts = (d + 1) * (d + 2) / 2;
    work.assign(net, net + npts * dim);
    for (int m = d; m > 0; --m) {
        const double* g = args[d - m].data();
        for (int kk = 0; kk < m; ++kk)
            for (int j = 0; j + kk < m; ++j) {
                double* q = work.data() + f64::tri_index(j, kk, m - 1) * dim;
                const double* p0 = work.data() + f64::tri_index(j, kk, m) * dim;
                const double* p1 = work.data() + f64::tri_index(j + 1, kk, m) * dim;
                const double* p2 = work.data() + f64::tri_index(j, kk + 1, m) * dim;
                // (index (j, kk) at degree m - 1 is never after the three read at degree m)
                for (int e = 0; e < dim; ++e) q[e] = f64::tri_lerp(p0[e], p1[e], p2[e], g[0], g[1], g[2]);
            }
    }
    std::copy(work.begin(), work.begin() + dim, out);
}

// One patch cut into its sub-triangles.
class PatchCutter {
public:
    PatchCutter(const double* net, int d, int dim, int k) : net_(net), d_(d), dim_(dim), k_(k), args_(d > 0 ? d : 1) {
        // the patch's sides (side_indices' order) halved into k pieces each
        const int row = (d + 1) * dim;
        for (int r = 0; r < 3; ++r) {
            std::vector<double> pieces(row), next;
            for (int q = 0; q <= d; ++q) {
                const int i = r == 0 ? f64::tri_index(q, 0, d) : r == 1 ? f64::tri_index(d - q, q, d) : f64::tri_index(0, q, d);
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

    // Sub-triangle t's net into out ((d + 1)(d + 2) / 2 points).
    void cut(const SubTriangle& t, double* out) {
        const int d = d_, dim = dim_;
        std::vector<double> row((d + 1) * dim);
        for (int r = 0; r < 3; ++r) {
            side_row(t, r, row.data());
            for (int q = 0; q <= d; ++q) {
                const int i = r == 0 ? f64::tri_index(q, 0, d) : r == 1 ? f64::tri_index(d - q, q, d) : f64::tri_index(0, q, d);
                std::copy(row.begin() + q * dim, row.begin() + (q + 1) * dim, out + i * dim);
            }
        }
        for (int kk = 1; kk < d; ++kk)
            for (int j = 1; j + kk < d; ++j) {
                const int i = d - j - kk;
                int a = 0;
                for (int c = 0; c < i; ++c) set_arg(a++, t.corner[0]);
                for (int c = 0; c < j; ++c) set_arg(a++, t.corner[1]);
                for (int c = 0; c < kk; ++c) set_arg(a++, t.corner[2]);
                blossom(net_, d, dim, args_.data(), out + f64::tri_index(j, kk, d) * dim, work_);
            }
    }

private:
    void set_arg(int a, const int p[2]) {
        args_[a][0] = static_cast<double>(k_ - p[0] - p[1]) / k_;
        args_[a][1] = static_cast<double>(p[0]) / k_;
        args_[a][2] = static_cast<double>(p[1]) / k_;
    }

    // The patch's point at lattice point p: on a side of the patch, that side's pieces' end;
    // inside, its blossom at p^d (the same bits for every sub-triangle at p).
    void vertex(const int p[2], double* out) {
        const int k = k_, d = d_, dim = dim_, row = (d + 1) * dim;
        auto end_of = [&](int r, int pos) {
            const double* src = pos < k ? sides_[r].data() + pos * row : sides_[r].data() + (k - 1) * row + d * dim;
            std::copy(src, src + dim, out);
        };
        if (p[1] == 0) return end_of(0, p[0]);
        if (p[0] + p[1] == k) return end_of(1, p[1]);
        if (p[0] == 0) return end_of(2, p[1]);
        for (int a = 0; a < d; ++a) set_arg(a, p);
        blossom(net_, d, dim, args_.data(), out, work_);
    }

    // Side r of sub-triangle t, from its corner kTriangleSide[r][0] to [1]: on a patch side,
    // that side's piece; between sub-triangles, the blossom of the lattice edge in one direction
    // (the lesser corner first, so both sub-triangles on it get the same bits) with the lattice
    // points' own values at its ends.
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
        for (int q = 0; q <= d; ++q) {
            double* at = row + (forward ? q : d - q) * dim;
            if (q == 0 || q == d) {
                vertex(q == 0 ? lo : hi, at);
                continue;
            }
            for (int c = 0; c < d; ++c) set_arg(c, c < d - q ? lo : hi);
            blossom(net_, d, dim, args_.data(), at, work_);
        }
    }

    const double* net_;
    int d_, dim_, k_;
    std::vector<double> sides_[3];
    std::vector<std::array<double, 3>> args_;
    std::vector<double> work_;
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

}  // namespace bezcore::tess
