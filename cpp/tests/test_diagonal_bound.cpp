// The diagonal bounds of tensor pieces (DiagonalSecond, net_bounds.hpp) and the grids they
// certify: each bound against the second derivative sampled along the same direction, on random
// polynomial and rational nets, and every triangle of the inner grid that tensor_levels_pieces
// picks with them (stitch_tensor, thin lines at random widths) against the surface sampled inside
// it. Independent of the bounds: the surface is evaluated directly from its Bernstein form.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "../src/tess/net_bounds.hpp"
#include "../src/tess/stitch.hpp"
#include "bezcore/adaptive_tessellation.hpp"
#include "check.hpp"
#include "random_strip_lines.hpp"

using namespace bezcore::tess;

namespace {

double bernstein(int n, int i, double t) {
    double c = 1;
    for (int k = 1; k <= i; ++k) c = c * (n - i + k) / k;
    return c * std::pow(t, i) * std::pow(1 - t, n - i);
}

// The rational patch of degree (m, n) at (u, v), float64.
void surface(const std::vector<NetPoint>& P, int m, int n, double u, double v, double* out) {
    double num[3] = {0, 0, 0}, den = 0;
    for (int a = 0; a <= m; ++a)
        for (int b = 0; b <= n; ++b) {
            const NetPoint& q = P[a * (n + 1) + b];
            const double B = bernstein(m, a, u) * bernstein(n, b, v) * q.w;
            for (int c = 0; c < 3; ++c) num[c] += B * q.x[c];
            den += B;
        }
    for (int c = 0; c < 3; ++c) out[c] = num[c] / den;
}

std::vector<NetPoint> random_net(std::mt19937& rng, int m, int n, bool rational) {
    std::uniform_real_distribution<double> x(-1, 1), lw(-1, 1);
    std::vector<NetPoint> P((m + 1) * (n + 1));
    for (NetPoint& q : P) q = {{x(rng), x(rng), 0.3 * x(rng)}, rational ? std::exp(lw(rng)) : 1.0};
    return P;
}

}  // namespace

int main() {
    // 1. Each piece's bound along (a, c) covers the sampled |D^2 S[(a, c), (a, c)]| over the piece
    // (second differences at steps 1e-3 and 5e-4 of the patch, Richardson-extrapolated, at 7 x 7
    // points inside), for directions along u, v, the diagonals and at random; for the interior's
    // pieces and for the strips' (TensorNetBounds::strip at random depths, all four sides); and
    // it is tighter than the sum of the sups somewhere.
    {
        std::mt19937 rng(31);
        std::uniform_real_distribution<double> angle(0, 6.283185307179586), unit(0, 1);
        bool covered = true;
        int tighter = 0, directions = 0;
        auto second = [](const std::vector<NetPoint>& P, int m, int n, double u, double v, const double* d, double h) {
            double lo[3], mid[3], hi[3], out[3];
            surface(P, m, n, u - h * d[0], v - h * d[1], lo);
            surface(P, m, n, u, v, mid);
            surface(P, m, n, u + h * d[0], v + h * d[1], hi);
            for (int c = 0; c < 3; ++c) out[c] = (hi[c] - 2 * mid[c] + lo[c]) / (h * h);
            return std::vector<double>(out, out + 3);
        };
        for (int trial = 0; trial < 48; ++trial) {
            const int m = 1 + trial % 4, n = 1 + (trial / 4) % 4;
            const bool rational = trial % 2 == 1, numerators = trial % 4 == 1;
            const std::vector<NetPoint> P = random_net(rng, m, n, rational);
            const TensorNetBounds nb(P.data(), m, n, numerators);
            // (piece, its parameter box u0, u1, v0, v1)
            std::vector<std::pair<SurfacePiece, std::vector<double>>> boxes;
            const std::vector<SurfacePiece> pieces = nb.pieces();
            for (int k = 0; k < kPieces * kPieces; ++k) {
                const double u0 = static_cast<double>(k / kPieces) / kPieces, v0 = static_cast<double>(k % kPieces) / kPieces;
                boxes.push_back({pieces[k], {u0, u0 + 1.0 / kPieces, v0, v0 + 1.0 / kPieces}});
            }
            for (int side = 0; side < 4; ++side) {
                const double depth = 0.02 + 0.5 * unit(rng);
                const std::vector<SurfacePiece> strip = nb.strip(side, depth);
                for (int k = 0; k < static_cast<int>(strip.size()); ++k) {
                    const double a0 = static_cast<double>(k) / kPieces, a1 = a0 + 1.0 / kPieces;
                    const double c0 = side == 0 || side == 3 ? 0 : 1 - depth, c1 = c0 + depth;
                    boxes.push_back({strip[k], side % 2 == 0 ? std::vector<double>{a0, a1, c0, c1}
                                                             : std::vector<double>{c0, c1, a0, a1}});
                }
            }
            for (const auto& [piece, box] : boxes) {
                CHECK(piece.diagonal != nullptr);
                if (!piece.diagonal) continue;
                const double t = angle(rng);
                const double dirs[5][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}, {std::cos(t), std::sin(t)}};
                for (const auto& d : dirs) {
                    double worst = 0;
                    for (int i = 1; i <= 7; ++i)
                        for (int j = 1; j <= 7; ++j) {
                            const double u = box[0] + (box[1] - box[0]) * i / 8.0, v = box[2] + (box[3] - box[2]) * j / 8.0;
                            const std::vector<double> coarse = second(P, m, n, u, v, d, 1e-3), fine = second(P, m, n, u, v, d, 5e-4);
                            double d2 = 0;
                            for (int c = 0; c < 3; ++c) {
                                const double r = (4 * fine[c] - coarse[c]) / 3;
                                d2 += r * r;
                            }
                            worst = std::max(worst, std::sqrt(d2));
                        }
                    const double bound = tensor_direction_bound(piece, d[0], d[1]);
                    const double sum = d[0] * d[0] * piece.b.uu + 2 * std::fabs(d[0] * d[1]) * piece.b.uv +
                                       d[1] * d[1] * piece.b.vv;
                    covered = covered && worst <= bound * (1 + 1e-6) + 1e-6;
                    tighter += bound < 0.8 * sum;
                    ++directions;
                }
            }
        }
        CHECK(covered);
        CHECK(tighter > directions / 10);  // the diagonal bounds do see what the sums miss
    }

    // 2. The grids: every inner-grid triangle of the levels found with the diagonal bounds stays
    // within the tolerance, sampled (barycentric 1/10 steps) against the surface, with the thin
    // lines of stitch_tensor at random widths and tolerances that vary from piece to piece; and
    // the diagonal bounds do save cells on some.
    {
        std::mt19937 rng(32);
        std::uniform_real_distribution<double> unit(0, 1);
        std::uniform_int_distribution<long> level(1, 12);
        bool within = true, effective = true;
        int fewer = 0, grids = 0;
        double tightest = 0;
        for (int trial = 0; trial < 80; ++trial) {
            const int m = 2 + trial % 2, n = 3;
            const bool rational = trial % 3 == 2;
            const std::vector<NetPoint> P = random_net(rng, m, n, rational);
            const std::vector<SurfacePiece> pieces = TensorNetBounds(P.data(), m, n, rational).pieces();
            // one tolerance for every piece, or (every other trial) each piece its own, up to 10x
            // apart (as the view's depths make them)
            const double eps = std::pow(10.0, -1 - 2 * unit(rng));
            std::vector<double> tol(pieces.size(), eps);
            if (trial % 2 == 1)
                for (double& e : tol) e = eps * std::pow(10.0, unit(rng));
            const long edges[4] = {level(rng), level(rng), level(rng), level(rng)};
            long nu = 0, nv = 0;
            tensor_levels_pieces(pieces, tol, 256, &nu, &nv, nullptr, nullptr, nullptr, edges);
            if (nu == 0) continue;
            // the same without the diagonal bounds: the sum bound alone, on the stitched grid
            std::vector<SurfacePiece> plain = pieces;
            for (SurfacePiece& p : plain) p.diagonal = nullptr;
            long pu = 0, pv = 0;
            tensor_levels_pieces(plain, tol, 256, &pu, &pv, nullptr, nullptr, nullptr, edges);
            effective = effective && nu >= std::max(edges[0], edges[2]) && nv >= std::max(edges[1], edges[3]) &&
                        pu >= std::max(edges[0], edges[2]) && pv >= std::max(edges[1], edges[3]) && nu * nv <= pu * pv;
            fewer += nu * nv < pu * pv;
            const StripLines lines = random_strip_lines(edges, nu, nv, rng, 0.5);
            LocalMesh mesh;
            stitch_tensor(edges, nu, nv, mesh, &lines);
            if (mesh.grid_first < 0) continue;
            ++grids;
            const int T = static_cast<int>(mesh.tris.size() / 3);
            for (int t = 0; t < T; ++t) {
                const int* v = &mesh.tris[3 * t];
                if (v[0] < mesh.grid_first || v[1] < mesh.grid_first || v[2] < mesh.grid_first) continue;
                double X[3][3];
                for (int c = 0; c < 3; ++c) surface(P, m, n, mesh.verts[v[c]].p[0], mesh.verts[v[c]].p[1], X[c]);
                // the least tolerance of the pieces its parameter box meets: its window's least is
                // at most that, and the bound holds the triangle to the window's
                double lo[2] = {1, 1}, hi[2] = {0, 0};
                for (int c = 0; c < 3; ++c)
                    for (int k = 0; k < 2; ++k) {
                        lo[k] = std::min(lo[k], mesh.verts[v[c]].p[k]);
                        hi[k] = std::max(hi[k], mesh.verts[v[c]].p[k]);
                    }
                double e = INFINITY;
                for (int pu = 0; pu < kPieces; ++pu)
                    for (int pv = 0; pv < kPieces; ++pv)
                        if (hi[0] >= static_cast<double>(pu) / kPieces && lo[0] <= static_cast<double>(pu + 1) / kPieces &&
                            hi[1] >= static_cast<double>(pv) / kPieces && lo[1] <= static_cast<double>(pv + 1) / kPieces)
                            e = std::min(e, tol[pu * kPieces + pv]);
                for (int i = 0; i <= 10; ++i)
                    for (int j = 0; i + j <= 10; ++j) {
                        const double l[3] = {i / 10.0, j / 10.0, (10 - i - j) / 10.0};
                        double u = 0, w = 0;
                        for (int c = 0; c < 3; ++c) {
                            u += l[c] * mesh.verts[v[c]].p[0];
                            w += l[c] * mesh.verts[v[c]].p[1];
                        }
                        double S[3], d2 = 0;
                        surface(P, m, n, u, w, S);
                        for (int c = 0; c < 3; ++c) {
                            const double lin = l[0] * X[0][c] + l[1] * X[1][c] + l[2] * X[2][c];
                            d2 += (S[c] - lin) * (S[c] - lin);
                        }
                        within = within && std::sqrt(d2) <= e * (1 + 1e-9);
                        tightest = std::max(tightest, std::sqrt(d2) / e);
                    }
            }
        }
        CHECK(within);
        CHECK(effective);
        CHECK(grids > 60);
        CHECK(fewer > 10);        // the diagonal bounds certify coarser grids on some nets
        CHECK(tightest > 0.3);    // and the samples come near the tolerance somewhere
    }
    // 3. End to end, a patch whose net reaches behind the near plane (a review's case): its
    // strips on screen are the world strips' pieces projected one by one, whose diagonal bounds
    // (the world net's) must not meet the pixel tolerance. Every triangle is sampled on screen
    // against the surface (the nearer of the projected 3-D interpolant and the 2-D one); with
    // the world diagonals kept there it measured 0.58 px for 0.5, certified.
    {
        const double net[16][3] = {
            {-1.3398764530697114, -1.4159684630293352, -1.3923388219318711},
            {-1.2076002190784183, -0.2690519386182465, -1.8209969846404397},
            {-1.0910763998611901, 0.2146295775980023, -1.3206394932883161},
            {-1.2219525029058278, 1.1335759704064325, -1.0959849399471899},
            {-0.44504701733847912, -1.0964168416762539, -1.514151722887497},
            {-0.29106436634741584, -0.25003729306998002, -2.0206474294701064},
            {-0.17606847630373418, 0.37496424872751793, 1.5339116730042297},
            {-0.5455314767409466, 1.0859534168198302, -1.8724843162413483},
            {0.61990299173634, -1.3279263444480052, -2.0186136213977983},
            {0.40454950307866561, -0.62058830089986272, -1.5602911040975365},
            {0.55354186733329658, 0.16532736682302071, -2.3870136811884186},
            {0.49814887744808589, 1.3217016626056899, -1.1782234158135587},
            {1.1859273727221138, -1.3826087849121769, -1.2059494571148659},
            {0.99353063728689861, -0.60412918953779282, -1.1846738742249707},
            {1.3242638755193334, 0.39920308016934974, -1.8582700633674949},
            {1.4143774516905552, 1.1990175863219359, -1.9494302867108171}};
        const double f = 1 / std::tan(3.141592653589793 / 6), nearp = 0.05;
        bezcore::TessView view;
        view.has_camera = true;
        view.near = nearp;
        view.f_px = f * 500;
        view.tan_x = view.tan_y = 1 / f;
        view.tolerance_px = 0.5;
        const double clip[16] = {f, 0, 0, 0, 0, f, 0, 0, 0, 0, 0, nearp, 0, 0, -1, 0};
        std::copy(clip, clip + 16, view.world_to_clip);
        bezcore::TessOptions opt;
        opt.float64 = true;
        std::vector<double> ctrl(&net[0][0], &net[0][0] + 48);
        bezcore::TessBatch batch;
        batch.ctrl = ctrl.data();
        batch.patches = 1;
        batch.degu = batch.degv = 3;
        batch.dim = 3;
        const bezcore::TessResult r = bezcore::tessellate_adaptive(batch, view, opt);
        std::vector<NetPoint> P(16);
        for (int i = 0; i < 16; ++i) P[i] = {{net[i][0], net[i][1], net[i][2]}, 1.0};
        auto screen = [&](const double* x, double* o) {
            o[0] = x[0] / -x[2] * view.f_px;
            o[1] = x[1] / -x[2] * view.f_px;
        };
        double worst = 0;
        const long T = static_cast<long>(r.triangles.size() / 3);
        for (long t = 0; t < T; ++t) {
            double X[3][3], Q[3][2], uv[3][2];
            for (int k = 0; k < 3; ++k) {
                const int v = r.triangles[3 * t + k];
                uv[k][0] = r.uv[2 * v];
                uv[k][1] = r.uv[2 * v + 1];
                surface(P, 3, 3, uv[k][0], uv[k][1], X[k]);
                screen(X[k], Q[k]);
            }
            for (int i = 0; i <= 10; ++i)
                for (int j = 0; i + j <= 10; ++j) {
                    const double l[3] = {i / 10.0, j / 10.0, (10 - i - j) / 10.0};
                    double u = 0, v = 0, L2[2] = {0, 0}, L3[3] = {0, 0, 0};
                    for (int k = 0; k < 3; ++k) {
                        u += l[k] * uv[k][0];
                        v += l[k] * uv[k][1];
                        for (int c = 0; c < 2; ++c) L2[c] += l[k] * Q[k][c];
                        for (int c = 0; c < 3; ++c) L3[c] += l[k] * X[k][c];
                    }
                    double x[3], p[2], p3[2];
                    surface(P, 3, 3, u, v, x);
                    screen(x, p);
                    screen(L3, p3);
                    worst = std::max(worst, std::min(std::hypot(p[0] - L2[0], p[1] - L2[1]), std::hypot(p[0] - p3[0], p[1] - p3[1])));
                }
        }
        CHECK(T > 1000 && r.near_clamped == 0 && r.capped == 0 && r.strips_uncertified == 0);  // certified
        CHECK(worst <= 0.5);
    }
    return bztest::finish("test_diagonal_bound");
}
