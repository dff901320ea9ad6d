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
#include "check.hpp"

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
    // (central differences, step 1e-4 of the patch, at 7 x 7 points inside), for directions along
    // u, v, the diagonals and at random; and it is tighter than the sum of the sups somewhere.
    {
        std::mt19937 rng(31);
        std::uniform_real_distribution<double> angle(0, 6.283185307179586);
        bool covered = true;
        int tighter = 0, directions = 0;
        for (int trial = 0; trial < 40; ++trial) {
            const int m = 2 + trial % 3, n = 2 + (trial / 3) % 3;
            const bool rational = trial % 2 == 1, numerators = trial % 4 == 1;
            const std::vector<NetPoint> P = random_net(rng, m, n, rational);
            const std::vector<SurfacePiece> pieces = TensorNetBounds(P.data(), m, n, numerators).pieces();
            for (int k = 0; k < kPieces * kPieces; ++k) {
                const SurfacePiece& piece = pieces[k];
                CHECK(piece.diagonal != nullptr);
                if (!piece.diagonal) continue;
                const double u0 = static_cast<double>(k / kPieces) / kPieces, v0 = static_cast<double>(k % kPieces) / kPieces;
                const double t = angle(rng);
                const double dirs[5][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}, {std::cos(t), std::sin(t)}};
                for (const auto& d : dirs) {
                    const double h = 1e-4;
                    double worst = 0;
                    for (int i = 1; i <= 7; ++i)
                        for (int j = 1; j <= 7; ++j) {
                            const double u = u0 + i / 8.0 / kPieces, v = v0 + j / 8.0 / kPieces;
                            double lo[3], mid[3], hi[3], d2 = 0;
                            surface(P, m, n, u - h * d[0], v - h * d[1], lo);
                            surface(P, m, n, u, v, mid);
                            surface(P, m, n, u + h * d[0], v + h * d[1], hi);
                            for (int c = 0; c < 3; ++c) {
                                const double s = (hi[c] - 2 * mid[c] + lo[c]) / (h * h);
                                d2 += s * s;
                            }
                            worst = std::max(worst, std::sqrt(d2));
                        }
                    const double bound = tensor_direction_bound(piece, d[0], d[1]);
                    const double sum = d[0] * d[0] * piece.b.uu + 2 * std::fabs(d[0] * d[1]) * piece.b.uv +
                                       d[1] * d[1] * piece.b.vv;
                    covered = covered && worst <= bound * (1 + 1e-5) + 1e-6;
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
    // lines of stitch_tensor at random widths; and the diagonal bounds do save cells on some.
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
            const double eps = std::pow(10.0, -1 - 2 * unit(rng));
            const std::vector<double> tol(pieces.size(), eps);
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
            StripLines lines = default_strip_lines(edges, nu, nv);
            for (int s = 0; s < 4; ++s) {
                lines.thin[s] = lines.thin[s] || unit(rng) < 0.5;
                lines.width[s] *= std::pow(2.0, -static_cast<int>(unit(rng) * 6));
            }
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
                        within = within && std::sqrt(d2) <= eps * (1 + 1e-9);
                        tightest = std::max(tightest, std::sqrt(d2) / eps);
                    }
            }
        }
        CHECK(within);
        CHECK(effective);
        CHECK(grids > 60);
        CHECK(fewer > 10);        // the diagonal bounds certify coarser grids on some nets
        CHECK(tightest > 0.3);    // and the samples come near the tolerance somewhere
    }
    return bztest::finish("test_diagonal_bound");
}
