// Triangular nets cut into sub-triangles (cpp/src/tess/triangle_split.cpp): each sub-triangle is
// the patch on its lattice triangle (checked by evaluating both, against a long double
// reference), the lattice covers the domain once, the same way round, and the sides are shared
// bit for bit: with the halves of halves of the patch's sides (so with a tensor patch across,
// cut by split_tensor_nets), between neighbouring sub-triangles, and at every lattice point.
#include <cmath>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "../src/tess/net_split.hpp"
#include "../src/tess/stitch.hpp"
#include "../src/tess/triangle_split.hpp"
#include "bezcore/bezier_math.hpp"
#include "check.hpp"

using namespace bezcore;
using namespace bezcore::tess;

static int index_of(int j, int k, int d) { return f64::tri_index(j, k, d); }

// The net (degree d, dim per point) at barycentric (u, v, w) by de Casteljau in long double.
static std::vector<long double> eval(const double* net, int d, int dim, long double u, long double v, long double w) {
    std::vector<long double> c(net, net + (d + 1) * (d + 2) / 2 * dim);
    for (int m = d; m > 0; --m)
        for (int kk = 0; kk < m; ++kk)
            for (int j = 0; j + kk < m; ++j)
                for (int e = 0; e < dim; ++e)
                    c[index_of(j, kk, m - 1) * dim + e] = u * c[index_of(j, kk, m) * dim + e] +
                                                          v * c[index_of(j + 1, kk, m) * dim + e] +
                                                          w * c[index_of(j, kk + 1, m) * dim + e];
    return std::vector<long double>(c.begin(), c.begin() + dim);
}

// Side r of a net (patch_sides.cpp's order), its points in the side's direction.
static std::vector<double> side(const double* net, int d, int dim, int r) {
    std::vector<double> out;
    for (int q = 0; q <= d; ++q) {
        const int i = r == 0 ? index_of(q, 0, d) : r == 1 ? index_of(d - q, q, d) : index_of(0, q, d);
        out.insert(out.end(), net + i * dim, net + (i + 1) * dim);
    }
    return out;
}

// The curve (d + 1 points) halved into k pieces, halves of halves in order.
static std::vector<std::vector<double>> pieces(const std::vector<double>& c, int d, int dim, int k) {
    if (k == 1) return {c};
    std::vector<double> l(c.size()), r(c.size());
    halve_curve(c.data(), d, dim, dim, l.data(), r.data());
    auto a = pieces(l, d, dim, k / 2), b = pieces(r, d, dim, k / 2);
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

static bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (std::signbit(a[i]) != std::signbit(b[i]) || a[i] != b[i]) return false;
    return true;
}

static std::vector<double> reversed(const std::vector<double>& c, int dim) {
    std::vector<double> out;
    for (int q = static_cast<int>(c.size()) / dim - 1; q >= 0; --q) out.insert(out.end(), c.begin() + q * dim, c.begin() + (q + 1) * dim);
    return out;
}

static void lattice_covers_the_domain_once() {
    for (int k : {1, 2, 4, 16, 64}) {
        const std::vector<SubTriangle> t = triangle_lattice(k);
        CHECK(static_cast<int>(t.size()) == k * k);
        long twice_area = 0;
        bool positive = true, inside = true;
        std::map<std::pair<std::pair<int, int>, std::pair<int, int>>, int> edges;
        for (const SubTriangle& s : t) {
            const int* a = s.corner[0];
            const int* b = s.corner[1];
            const int* c = s.corner[2];
            const long cross = static_cast<long>(b[0] - a[0]) * (c[1] - a[1]) - static_cast<long>(b[1] - a[1]) * (c[0] - a[0]);
            positive = positive && cross == 1;
            twice_area += cross;
            for (int i = 0; i < 3; ++i) inside = inside && s.corner[i][0] >= 0 && s.corner[i][1] >= 0 && s.corner[i][0] + s.corner[i][1] <= k;
            for (int r = 0; r < 3; ++r) {  // each directed edge once; an inner edge once each way
                const int* p = s.corner[kTriangleSide[r][0]];
                const int* q = s.corner[kTriangleSide[r][1]];
                // (sides 0 and 1 run round the triangle, side 2 against it)
                const bool round = r != 2;
                const auto e = round ? std::make_pair(std::make_pair(p[0], p[1]), std::make_pair(q[0], q[1]))
                                     : std::make_pair(std::make_pair(q[0], q[1]), std::make_pair(p[0], p[1]));
                edges[e] += 1;
            }
        }
        CHECK(positive && inside && twice_area == static_cast<long>(k) * k);
        bool manifold = true;
        int boundary = 0;
        for (const auto& [e, n] : edges) {
            manifold = manifold && n == 1;
            const auto back = edges.find({e.second, e.first});
            if (back == edges.end()) ++boundary;
        }
        CHECK(manifold && boundary == 3 * k);
    }
}

static void sub_triangles_are_the_patch_and_share_their_sides(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> coord(-3, 3), weight(0.3, 3);
    for (int trial = 0; trial < 40; ++trial) {
        const int d = 1 + trial % 5, dim = trial % 3 == 0 ? 4 : 3, k = 1 << (trial % 4);
        const int npts = (d + 1) * (d + 2) / 2;
        std::vector<double> net(npts * dim);
        for (int i = 0; i < npts; ++i) {
            const double w = dim == 4 ? weight(rng) : 1.0;
            for (int e = 0; e < 3; ++e) net[i * dim + e] = coord(rng) * w;
            if (dim == 4) net[i * dim + 3] = w;
        }
        const std::vector<double> sub = split_triangle_nets(net.data(), 1, d, dim, k);
        const std::vector<SubTriangle> lattice = triangle_lattice(k);
        CHECK(sub.size() == static_cast<std::size_t>(k * k * npts * dim));
        // each sub-triangle is the patch there (homogeneous points, so rational nets too)
        double worst = 0, size = 0;
        for (double x : net) size = std::max(size, std::fabs(x));
        for (int t = 0; t < k * k; ++t) {
            const SubTriangle& s = lattice[t];
            for (int sample = 0; sample < 6; ++sample) {
                std::uniform_real_distribution<double> unit(0, 1);
                double a = unit(rng), b = unit(rng);
                if (a + b > 1) a = 1 - a, b = 1 - b;
                const long double lam[3] = {1.0L - a - b, a, b};
                long double S = 0, T = 0;
                for (int c = 0; c < 3; ++c) S += lam[c] * s.corner[c][0], T += lam[c] * s.corner[c][1];
                S /= k;
                T /= k;
                const auto ref = eval(net.data(), d, dim, 1 - S - T, S, T);
                const auto got = eval(sub.data() + t * npts * dim, d, dim, lam[0], lam[1], lam[2]);
                for (int e = 0; e < dim; ++e) worst = std::max(worst, static_cast<double>(std::fabs(ref[e] - got[e])));
            }
        }
        CHECK(worst <= 1e-13 * size);
        // sides on the patch's sides: that side's halves of halves, in its direction
        std::vector<std::vector<double>> patch_pieces[3];
        for (int r = 0; r < 3; ++r) patch_pieces[r] = pieces(side(net.data(), d, dim, r), d, dim, k);
        std::map<std::vector<int>, std::vector<double>> inner;  // lattice edge (lesser end first) -> its row
        std::map<std::pair<int, int>, std::vector<double>> corners;
        bool on_sides = true, inner_same = true, corners_same = true;
        int inner_pairs = 0;
        for (int t = 0; t < k * k; ++t) {
            const double* n = sub.data() + t * npts * dim;
            for (int r = 0; r < 3; ++r) {
                const std::vector<double> row = side(n, d, dim, r);
                int piece = -1;
                const int ps = patch_side_of(lattice[t], r, k, &piece);
                const int* p = lattice[t].corner[kTriangleSide[r][0]];
                const int* q = lattice[t].corner[kTriangleSide[r][1]];
                if (ps >= 0) {
                    on_sides = on_sides && same_bits(row, patch_pieces[ps][piece]);
                    continue;
                }
                const bool forward = std::make_pair(p[0], p[1]) < std::make_pair(q[0], q[1]);
                const std::vector<int> key = forward ? std::vector<int>{p[0], p[1], q[0], q[1]} : std::vector<int>{q[0], q[1], p[0], p[1]};
                const std::vector<double> canonical = forward ? row : reversed(row, dim);
                const auto found = inner.find(key);
                if (found == inner.end()) {
                    inner[key] = canonical;
                } else {
                    inner_same = inner_same && same_bits(found->second, canonical);
                    ++inner_pairs;
                }
            }
            for (int c = 0; c < 3; ++c) {
                const int corner = c == 0 ? index_of(0, 0, d) : c == 1 ? index_of(d, 0, d) : index_of(0, d, d);
                const std::vector<double> x(n + corner * dim, n + (corner + 1) * dim);
                const auto at = std::make_pair(lattice[t].corner[c][0], lattice[t].corner[c][1]);
                const auto found = corners.find(at);
                if (found == corners.end()) corners[at] = x;
                else corners_same = corners_same && same_bits(found->second, x);
            }
        }
        CHECK(on_sides && inner_same && corners_same);
        CHECK(inner_pairs == static_cast<int>(inner.size()) && inner_pairs == 3 * k * (k - 1) / 2);
    }
}

// A tensor patch whose side v = 0 is the triangle's side w = 0 (the other way round): both cut
// at k make the same pieces along it, bit for bit.
static void a_tensor_patch_across_cuts_the_side_alike(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> coord(-3, 3);
    const int d = 3, dim = 3, npts = 10;
    for (int k : {2, 4, 8}) {
        std::vector<double> tri(npts * dim), quad(16 * dim);
        for (double& x : tri) x = coord(rng);
        for (double& x : quad) x = coord(rng);
        const std::vector<double> row = side(tri.data(), d, dim, 0);
        for (int a = 0; a <= 3; ++a)  // quad row-major a * 4 + b; its side v = 0 is b = 0, along u
            for (int e = 0; e < dim; ++e) quad[(a * 4) * dim + e] = row[(3 - a) * dim + e];
        const std::vector<double> ts = split_triangle_nets(tri.data(), 1, d, dim, k);
        const std::vector<double> qs = split_tensor_nets(quad.data(), 1, 3, 3, dim, k);
        const std::vector<SubTriangle> lattice = triangle_lattice(k);
        int matched = 0;
        for (int t = 0; t < k * k; ++t) {
            int piece = -1;
            if (patch_side_of(lattice[t], 0, k, &piece) != 0) continue;
            const std::vector<double> mine = side(ts.data() + t * npts * dim, d, dim, 0);
            // the quad's sub-patch (i, 0) covers u in [i, i + 1] / k: piece t of the triangle's side is the quad's k - 1 - t
            const int i = k - 1 - piece;
            std::vector<double> theirs;
            for (int a = 0; a <= 3; ++a) {
                const double* q = qs.data() + (i * k) * 16 * dim + (a * 4) * dim;
                theirs.insert(theirs.end(), q, q + dim);
            }
            matched += same_bits(mine, reversed(theirs, dim));
        }
        CHECK(matched == k);
    }
}

int main() {
    std::mt19937_64 rng(20261225);
    lattice_covers_the_domain_once();
    sub_triangles_are_the_patch_and_share_their_sides(rng);
    a_tensor_patch_across_cuts_the_side_alike(rng);
    return bztest::finish("test_triangle_split");
}
