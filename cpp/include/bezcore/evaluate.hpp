// CPU evaluation of tensor-product and triangular Bezier patches: points, derivatives, normals.
//
// The default (method Bernstein, precision F64) computes in float64 whatever the input and output
// types (float32 results are the float64 values rounded once), on SIMD lanes across points and
// OpenMP threads across patches; other methods and precisions run per point (eval_methods.cpp).
// Results do not depend on the instruction set or the thread count: no FMA contraction, and
// every lane performs the scalar operation sequence of kernels/bezier_math.h.
#pragma once
#include <cstdint>
#include <string>

namespace bezcore {

enum class Real { F32, F64 };

// Evaluation methods (docs/METHODS.md). Bernstein in float64 is the SIMD fast path; the others
// run per point in their working precision (eval_methods.cpp).
enum class Method { Bernstein, DeCasteljau, Horner, VS, Forward, Compensated };

// Where the results go; a null pointer means "not asked for". Each output is
// P x (points per patch) x 3, C-contiguous, of type `out_type`.
struct EvalOutputs {
    void* points = nullptr;
    void* normals = nullptr;
    void* du = nullptr;
    void* dv = nullptr;
    void* duu = nullptr;
    void* duv = nullptr;
    void* dvv = nullptr;
};

struct EvalJob {
    const void* ctrl = nullptr;  // P x (control points per patch) x dim, C-contiguous
    Real ctrl_type = Real::F64;
    long patches = 0;
    int degu = 0, degv = 0;  // triangles: degu = total degree
    int dim = 3;             // 3, or 4 for homogeneous rational points
    // Sampling: grid > 0 samples a regular grid (tensor: grid x grid; triangles: grid (grid+1)/2
    // points in BezierView order); otherwise `params` holds `nparams` points:
    // tensor (u, v) pairs, triangles barycentric (u, v, w) triples.
    int grid = 0;
    const double* params = nullptr;
    long nparams = 0;
    // Or (tensor patches, with grid = 0 and no params) the product grid of grid_u[0..grid_nu)
    // and grid_v[0..grid_nv), row-major (u outer), each point exactly as `params` would give it
    // (r = 1 - s): what adaptive tessellation's inner grids need, at a grid's cost.
    const double* grid_u = nullptr;
    const double* grid_v = nullptr;
    int grid_nu = 0, grid_nv = 0;
    int derivatives = 0;  // 0, 1 or 2
    bool normals = false;
    Real out_type = Real::F32;
    EvalOutputs out;
    // PN kinds: a separate normal patch gives the normals (same sampling), dim 3.
    const void* normal_ctrl = nullptr;
    int ndegu = 0, ndegv = 0;
    int threads = 0;  // 0: the current default
    Method method = Method::Bernstein;
    Real precision = Real::F64;  // working precision of the method (independent of out_type)
    bool vs_reflect = true;      // Volk-Schumaker's reflection for s >= 1/2 (off only in tests)
};

// Numbers of points per patch the job produces.
long samples_per_patch(const EvalJob& job, bool triangular);

// Throw EvaluationError for a bad job (degrees, dims, a rational weight vanishing in the domain);
// otherwise fill the outputs. Both release no locks and allocate nothing per point.
void evaluate_tensor(const EvalJob& job);
// Only the checks (degrees, dims, rational weights), for backends that compute elsewhere.
void check_evaluation(const EvalJob& job, bool triangular);
void evaluate_triangles(const EvalJob& job);

// The a-priori bound on the absolute error of the points the job would compute (max over
// patches and components; docs/METHODS.md), including the rounding to out_type. Checks the job.
double error_bound(const EvalJob& job, bool triangular);
// A method name ("bernstein", "decasteljau", ...) to the enum; EvaluationError if unknown.
Method method_from_name(const std::string& name);

}  // namespace bezcore
