// The midpoint split of tessellate's sub-patches (cpp/src/tess/net_split.cpp): each sub-patch
// is the patch on its parameter square (checked by evaluating both), and the halves a side is
// cut into are the same bits whichever patch holds the side and whichever way it runs, so
// neighbours cut alike keep their shared sides equal (the tessellation's crack-free rule).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>
#include <vector>

#include "../src/tess/net_split.hpp"
#include "check.hpp"

using namespace bezcore::tess;

// The tensor net (degree (m, n), dim doubles a point, row-major a * (n + 1) + b) at (u, v) by
// de Casteljau in float64: the reference the sub-patches are held to.
static std::vector<double> eval(const std::vector<double>& net, long at, int m, int n, int dim, double u, double v) {
    std::vector<double> rows((m + 1) * dim);
    for (int a = 0; a <= m; ++a) {
        std::vector<double> c(net.begin() + at + a * (n + 1) * dim, net.begin() + at + (a + 1) * (n + 1) * dim);
        for (int r = 1; r <= n; ++r)
            for (int b = 0; b + r <= n; ++b)
                for (int e = 0; e < dim; ++e) c[b * dim + e] = (1 - v) * c[b * dim + e] + v * c[(b + 1) * dim + e];
        for (int e = 0; e < dim; ++e) rows[a * dim + e] = c[e];
    }
    for (int r = 1; r <= m; ++r)
        for (int a = 0; a + r <= m; ++a)
            for (int e = 0; e < dim; ++e) rows[a * dim + e] = (1 - u) * rows[a * dim + e] + u * rows[(a + 1) * dim + e];
    return std::vector<double>(rows.begin(), rows.begin() + dim);
}

// Side s of a net (0: v = 0, 1: u = 1, 2: v = 1, 3: u = 0), its points in the side's direction.
static std::vector<double> side(const std::vector<double>& net, long at, int m, int n, int dim, int s) {
    std::vector<double> out;
    const int count = (s == 0 || s == 2) ? m + 1 : n + 1;
    for (int k = 0; k < count; ++k) {
        const int a = (s == 0 || s == 2) ? k : (s == 1 ? m : 0), b = (s == 0 || s == 2) ? (s == 0 ? 0 : n) : k;
        for (int e = 0; e < dim; ++e) out.push_back(net[at + (a * (n + 1) + b) * dim + e]);
    }
    return out;
}

// The curve cut into k pieces by halving (k a power of two), piece after piece.
static std::vector<std::vector<double>> pieces(const std::vector<double>& c, int n, int dim, int k) {
    std::vector<std::vector<double>> cur{c};
    for (int size = 1; size < k; size *= 2) {
        std::vector<std::vector<double>> next;
        for (const auto& q : cur) {
            std::vector<double> l(q.size()), r(q.size());
            halve_curve(q.data(), n, dim, dim, l.data(), r.data());
            next.push_back(l);
            next.push_back(r);
        }
        cur.swap(next);
    }
    return cur;
}

// The same doubles bit for bit (== takes -0 for +0 and no NaN for itself).
static bool same_bits(const double* a, const double* b, std::size_t n) { return std::memcmp(a, b, n * sizeof(double)) == 0; }
static bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && same_bits(a.data(), b.data(), a.size());
}

static std::vector<double> reversed(const std::vector<double>& c, int dim) {
    std::vector<double> out;
    for (long k = static_cast<long>(c.size()) / dim - 1; k >= 0; --k)
        for (int e = 0; e < dim; ++e) out.push_back(c[k * dim + e]);
    return out;
}

int main() {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> coord(-3.0, 3.0), weight(0.3, 3.0);
    for (int dim : {3, 4})
        for (int m : {1, 2, 3, 5})
            for (int n : {1, 3, 4}) {
                std::vector<double> net;
                for (int i = 0; i < (m + 1) * (n + 1); ++i) {
                    const double w = dim == 4 ? weight(rng) : 1.0;
                    for (int e = 0; e < 3; ++e) net.push_back(coord(rng) * w);  // homogeneous (w x, w)
                    if (dim == 4) net.push_back(w);
                }
                for (int k : {1, 2, 4, 8}) {
                    const std::vector<double> sub = split_tensor_nets(net.data(), 1, m, n, dim, k);
                    const long size = static_cast<long>(m + 1) * (n + 1) * dim;
                    CHECK(static_cast<long>(sub.size()) == k * k * size);
                    double worst = 0;
                    for (int i = 0; i < k; ++i)
                        for (int j = 0; j < k; ++j) {
                            const long at = (static_cast<long>(i) * k + j) * size;
                            for (double s : {0.0, 0.3, 0.71, 1.0})
                                for (double t : {0.0, 0.45, 1.0}) {
                                    const std::vector<double> a = eval(sub, at, m, n, dim, s, t);
                                    const std::vector<double> b = eval(net, 0, m, n, dim, (i + s) / k, (j + t) / k);
                                    for (int e = 0; e < dim; ++e) worst = std::max(worst, std::fabs(a[e] - b[e]));
                                }
                        }
                    CHECK(worst < 1e-12);
                    // every sub-patch side on a patch side is that side's own pieces, bit for bit,
                    // and the reversed side gives the same pieces mirrored
                    const int len[4] = {m, n, m, n};
                    for (int s = 0; s < 4; ++s) {
                        const std::vector<double> whole = side(net, 0, m, n, dim, s);
                        const auto own = pieces(whole, len[s], dim, k);
                        const auto back = pieces(reversed(whole, dim), len[s], dim, k);
                        for (int q = 0; q < k; ++q) {
                            const int i = (s == 0 || s == 2) ? q : (s == 1 ? k - 1 : 0);
                            const int j = (s == 0 || s == 2) ? (s == 0 ? 0 : k - 1) : q;
                            const long at = (static_cast<long>(i) * k + j) * size;
                            CHECK(side(sub, at, m, n, dim, s) == own[q]);
                            CHECK(reversed(back[k - 1 - q], dim) == own[q]);
                        }
                    }
                    // neighbours inside the patch share their side: (i, j)'s u = 1 is (i + 1, j)'s u = 0
                    for (int i = 0; i + 1 < k; ++i)
                        for (int j = 0; j < k; ++j)
                            CHECK(side(sub, (static_cast<long>(i) * k + j) * size, m, n, dim, 1) ==
                                  side(sub, (static_cast<long>(i + 1) * k + j) * size, m, n, dim, 3));
                    for (int i = 0; i < k; ++i)
                        for (int j = 0; j + 1 < k; ++j)
                            CHECK(side(sub, (static_cast<long>(i) * k + j) * size, m, n, dim, 2) ==
                                  side(sub, (static_cast<long>(i) * k + j + 1) * size, m, n, dim, 0));
                }
            }
    // a patch holding the net transposed (u and v swapped) cuts its sides into the same bits:
    // inside a sub-patch the order of the halvings differs, on the patch's sides it does not
    {
        const int m = 3, n = 2, dim = 4, k = 4;
        std::vector<double> net, trans(static_cast<std::size_t>((m + 1) * (n + 1) * dim));
        for (int i = 0; i < (m + 1) * (n + 1); ++i) {
            const double w = weight(rng);
            for (int e = 0; e < 3; ++e) net.push_back(coord(rng) * w);
            net.push_back(w);
        }
        for (int a = 0; a <= m; ++a)
            for (int b = 0; b <= n; ++b)
                for (int e = 0; e < dim; ++e) trans[(b * (m + 1) + a) * dim + e] = net[(a * (n + 1) + b) * dim + e];
        const std::vector<double> s1 = split_tensor_nets(net.data(), 1, m, n, dim, k);
        const std::vector<double> s2 = split_tensor_nets(trans.data(), 1, n, m, dim, k);
        const long size = static_cast<long>(m + 1) * (n + 1) * dim;
        const int across[4] = {3, 2, 1, 0};  // side s of the net is side across[s] of its transpose
        for (int i = 0; i < k; ++i)
            for (int j = 0; j < k; ++j) {
                const bool on[4] = {j == 0, i == k - 1, j == k - 1, i == 0};
                for (int s = 0; s < 4; ++s)
                    if (on[s])
                        CHECK(side(s1, (static_cast<long>(i) * k + j) * size, m, n, dim, s) ==
                              side(s2, (static_cast<long>(j) * k + i) * size, n, m, dim, across[s]));
            }
    }
    bool threw = false;
    try {
        std::vector<double> net(16 * 3, 0.0);
        split_tensor_nets(net.data(), 1, 3, 3, 3, 3);
    } catch (const std::invalid_argument&) {
        threw = true;
    }
    CHECK(threw);
    // halve_rows and quarter_rows (many curves at once, the bounds' pieces) give each curve the
    // bits halve_curve gives it alone: widths of any remainder against the vectors, degrees to 40,
    // and the input taken as the left output
    std::uniform_int_distribution<int> wide(1, 45), degree(1, 40);
    for (int trial = 0; trial < 200; ++trial) {
        const int n = degree(rng), width = wide(rng);
        std::vector<double> rows(static_cast<std::size_t>((n + 1) * width));
        for (double& x : rows) x = coord(rng) * (trial % 7 == 0 ? 1e-300 : 1.0);
        if (trial % 5 == 0) {  // signed zeros, an infinity and a NaN travel as the curve split has them
            rows[0] = -0.0;
            rows[rows.size() / 2] = trial % 2 ? INFINITY : NAN;
        }
        std::vector<double> left(rows.size()), right(rows.size()), four(4 * rows.size());
        halve_rows(rows.data(), n, width, left.data(), right.data());
        quarter_rows(rows.data(), n, width, four.data());
        for (int e = 0; e < width; ++e) {
            std::vector<double> curve(n + 1);
            for (int i = 0; i <= n; ++i) curve[i] = rows[i * width + e];
            const auto own = pieces(curve, n, 1, 4);
            std::vector<double> l(n + 1), r(n + 1);
            halve_curve(curve.data(), n, 1, 1, l.data(), r.data());
            for (int i = 0; i <= n; ++i) {
                CHECK(same_bits(&left[i * width + e], &l[i], 1) && same_bits(&right[i * width + e], &r[i], 1));
                for (int p = 0; p < 4; ++p) CHECK(same_bits(&four[(p * (n + 1) + i) * width + e], &own[p][i], 1));
            }
        }
        std::vector<double> in_place = rows;
        halve_rows(in_place.data(), n, width, in_place.data(), right.data());
        CHECK(same_bits(in_place, left));
    }
    // quarter_net (the bounds' 4 x 4 pieces: rows, then columns laid out as rows) gives each piece
    // the bits of cutting every column along u, then every row of each strip along v, by halve_curve
    std::uniform_int_distribution<int> small(1, 12), dims(1, 10);
    for (int trial = 0; trial < 60; ++trial) {
        const int m = small(rng), n = small(rng), dim = dims(rng);
        const long size = static_cast<long>(m + 1) * (n + 1) * dim;
        std::vector<double> net(size), got(16 * size), want(16 * size);
        for (double& x : net) x = coord(rng);
        net[trial % net.size()] = -0.0;
        quarter_net(net.data(), m, n, dim, got.data());
        for (int e = 0; e < dim; ++e) {  // each coordinate on its own (halve_curve takes up to 4)
            std::vector<std::vector<std::vector<double>>> strips;  // [b][pu]: column b cut along u
            for (int b = 0; b <= n; ++b) {
                std::vector<double> column;
                for (int a = 0; a <= m; ++a) column.push_back(net[(a * (n + 1) + b) * dim + e]);
                strips.push_back(pieces(column, m, 1, 4));
            }
            for (int pu = 0; pu < 4; ++pu)
                for (int a = 0; a <= m; ++a) {
                    std::vector<double> row;  // row a of strip pu, cut along v
                    for (int b = 0; b <= n; ++b) row.push_back(strips[b][pu][a]);
                    const auto cells = pieces(row, n, 1, 4);
                    for (int pv = 0; pv < 4; ++pv)
                        for (int b = 0; b <= n; ++b)
                            want[(pu * 4 + pv) * size + (a * (n + 1) + b) * dim + e] = cells[pv][b];
                }
        }
        CHECK(same_bits(got, want));
    }
    return bztest::finish("test_net_split");
}
