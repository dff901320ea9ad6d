// The CPU evaluator: an analytic plane, a rational weight that vanishes, identical results on
// every SIMD path.
#include <cmath>
#include <cstring>
#include <vector>

#include "bezcore/cpu_features.hpp"
#include "bezcore/errors.hpp"
#include "bezcore/evaluate.hpp"
#include "check.hpp"

using namespace bezcore;

int main() {
    // bilinear patch of the plane z = 0 spanned by (2,0,0) and (0,3,0): S(u,v) = (2u, 3v, 0)
    std::vector<double> plane = {0, 0, 0, 0, 3, 0, 2, 0, 0, 2, 3, 0};
    const int N = 5;
    std::vector<double> pts(N * N * 3), nrm(N * N * 3);
    EvalJob job;
    job.ctrl = plane.data();
    job.patches = 1;
    job.degu = job.degv = 1;
    job.grid = N;
    job.normals = true;
    job.out_type = Real::F64;
    job.out.points = pts.data();
    job.out.normals = nrm.data();
    evaluate_tensor(job);
    for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j) {
            const double* p = &pts[(i * N + j) * 3];
            CHECK(p[0] == 2.0 * i / (N - 1) && p[1] == 3.0 * j / (N - 1) && p[2] == 0);
            const double* n = &nrm[(i * N + j) * 3];
            CHECK(n[0] == 0 && n[1] == 0 && n[2] == 1);
        }
    // weights (1, -1, 1) along u: the weight vanishes inside the domain
    std::vector<double> rat = {0, 0, 0, 1, 0, 1, 0, 1, -1, 0, 0, -1, -1, -1, 0, -1, 2, 0, 0, 1, 2, 1, 0, 1};
    EvalJob bad = job;
    bad.ctrl = rat.data();
    bad.degu = 2;
    bad.degv = 1;
    bad.dim = 4;
    bool threw = false;
    try {
        evaluate_tensor(bad);
    } catch (const EvaluationError&) {
        threw = true;
    }
    CHECK(threw);
    // every SIMD path gives the same bits
    std::vector<float> ctrl(64 * 16 * 3);
    for (std::size_t i = 0; i < ctrl.size(); ++i) ctrl[i] = std::sin(0.37f * i) * 10;
    std::vector<std::vector<float>> results;
    for (Isa isa : supported_isas()) {
        set_isa(isa_name(isa));
        std::vector<float> p(64 * 17 * 17 * 3), n(p.size()), du(p.size());
        EvalJob j;
        j.ctrl = ctrl.data();
        j.ctrl_type = Real::F32;
        j.patches = 64;
        j.degu = j.degv = 3;
        j.grid = 17;
        j.derivatives = 1;
        j.normals = true;
        j.out.points = p.data();
        j.out.normals = n.data();
        j.out.du = du.data();
        evaluate_tensor(j);
        p.insert(p.end(), n.begin(), n.end());
        p.insert(p.end(), du.begin(), du.end());
        results.push_back(p);
    }
    for (const auto& r : results) CHECK(std::memcmp(r.data(), results[0].data(), r.size() * sizeof(float)) == 0);
    // A product grid gives the bits of the same points given one by one (params), on every
    // SIMD path: polynomial bicubic and (2, 4), rational, a collapsed edge (limit normals), PN
    // normals, and the ways without a product grid kernel (another method, a huge weight ratio).
    {
        // a small grid, and one whose 70 columns cross the kernel's blocks of 32
        std::vector<double> long_v;
        for (int j = 0; j < 70; ++j) long_v.push_back(j == 69 ? 1.0 : std::fmod(0.37 * j, 1.0));
        const std::vector<std::vector<double>> grid_u = {{0, 1.0 / 12, 0.25, 0.3, 0.5, 0.7, 11.0 / 12, 0.999, 1},
                                                         {0, 0.6, 1}};
        const std::vector<std::vector<double>> grid_v = {{0, 0.1, 1.0 / 3, 0.45, 0.8, 1}, long_v};
        struct Case {
            int m, n, dim;
            bool collapse, pn, huge;
            Method method;
        };
        const Case cases[] = {{3, 3, 3, false, false, false, Method::Bernstein}, {2, 4, 3, false, false, false, Method::Bernstein},
                              {3, 3, 4, false, false, false, Method::Bernstein}, {3, 3, 3, true, false, false, Method::Bernstein},
                              {3, 3, 3, false, true, false, Method::Bernstein}, {3, 3, 3, false, false, false, Method::DeCasteljau},
                              {3, 3, 4, false, false, true, Method::Bernstein}};
        int compared = 0;
        for (Isa isa : supported_isas()) {
            set_isa(isa_name(isa));
            for (std::size_t g = 0; g < grid_u.size(); ++g) {
                const double* us = grid_u[g].data();
                const double* vs = grid_v[g].data();
                const int nu = static_cast<int>(grid_u[g].size()), nv = static_cast<int>(grid_v[g].size()), K = nu * nv;
                std::vector<double> uv;
                for (int i = 0; i < nu; ++i)
                    for (int j = 0; j < nv; ++j) uv.insert(uv.end(), {us[i], vs[j]});
                for (const Case& c : cases) {
                    const int npts = (c.m + 1) * (c.n + 1);
                    std::vector<double> net(2 * npts * c.dim), pn(2 * 16 * 3);
                    for (std::size_t i = 0; i < net.size(); ++i) net[i] = std::sin(0.91 * i + c.m) * 4;
                    if (c.dim == 4)
                        for (int q = 0; q < 2 * npts; ++q) net[q * 4 + 3] = 1.5 + std::sin(1.3 * q) * (c.huge && q % npts == 0 ? 0 : 0.7);
                    if (c.huge) net[(npts - 1) * 4 + 3] = 1e5;  // a corner weight far from the others
                    if (c.collapse)  // the row a = 0 of the first patch is one point: S_v = 0 on u = 0
                        for (int b = 1; b <= c.n; ++b)
                            for (int k = 0; k < c.dim; ++k) net[b * c.dim + k] = net[k];
                    for (std::size_t i = 0; i < pn.size(); ++i) pn[i] = std::cos(0.7 * i);
                    std::vector<double> a(2 * K * 3 * 7), b(a.size());
                    auto run_one = [&](bool product, std::vector<double>& out) {
                        EvalJob j;
                        j.ctrl = net.data();
                        j.patches = 2;
                        j.degu = c.m;
                        j.degv = c.n;
                        j.dim = c.dim;
                        j.method = c.method;
                        j.derivatives = 2;
                        j.normals = true;
                        j.out_type = Real::F64;
                        if (c.pn) {
                            j.normal_ctrl = pn.data();
                            j.ndegu = j.ndegv = 3;
                        }
                        double* o = out.data();
                        const long step = 2L * K * 3;
                        j.out = {o, o + step, o + 2 * step, o + 3 * step, o + 4 * step, o + 5 * step, o + 6 * step};
                        if (product) {
                            j.grid_u = us;
                            j.grid_nu = nu;
                            j.grid_v = vs;
                            j.grid_nv = nv;
                        } else {
                            j.params = uv.data();
                            j.nparams = K;
                        }
                        evaluate_tensor(j);
                    };
                    run_one(false, a);
                    run_one(true, b);
                    CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
                    ++compared;
                }
            }
        }
        CHECK(compared == 7 * 2 * static_cast<int>(supported_isas().size()));
        const double* us = grid_u[0].data();
        const double* vs = grid_v[0].data();
        const int nu = static_cast<int>(grid_u[0].size()), nv = static_cast<int>(grid_v[0].size()), K = nu * nv;
        std::vector<double> uv;
        for (int i = 0; i < nu; ++i)
            for (int j = 0; j < nv; ++j) uv.insert(uv.end(), {us[i], vs[j]});
        // Refused: a product grid on triangles, with parameters, one direction only, outside [0, 1].
        auto refused = [&](auto edit, bool triangular) {
            std::vector<double> buf(2 * K * 3);
            EvalJob j = job;
            j.out = {buf.data(), buf.data() + K * 3};
            j.grid = 0;
            j.grid_u = us;
            j.grid_nu = nu;
            j.grid_v = vs;
            j.grid_nv = nv;
            edit(j);
            try {
                triangular ? evaluate_triangles(j) : evaluate_tensor(j);
            } catch (const EvaluationError&) {
                return true;
            }
            return false;
        };
        const double outside[] = {0, 1.5};
        CHECK(refused([](EvalJob&) {}, true));
        CHECK(refused([&](EvalJob& j) { j.params = uv.data(), j.nparams = K; }, false));
        CHECK(refused([](EvalJob& j) { j.grid_nv = 0; }, false));
        CHECK(refused([&](EvalJob& j) { j.grid_u = outside, j.grid_nu = 2; }, false));
        CHECK(refused([](EvalJob& j) { j.method = Method::Forward; }, false));
        CHECK(!refused([](EvalJob&) {}, false));
    }
    std::printf("SIMD paths compared: %zu\n", results.size());
    return bztest::finish("test_evaluate");
}
