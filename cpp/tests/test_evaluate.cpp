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
    std::printf("SIMD paths compared: %zu\n", results.size());
    return bztest::finish("test_evaluate");
}
