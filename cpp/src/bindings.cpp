// Every pybind11 line of bezcore, and nothing else: conversions between NumPy and the core's
// plain data, GIL release around the heavy calls, and the exception mapping.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <stdexcept>

#include "bezcore/adaptive_tessellation.hpp"
#include "bezcore/joined_sides.hpp"
#include "bezcore/cpu_features.hpp"
#include "bezcore/errors.hpp"
#include "bezcore/evaluate.hpp"
#include "bezcore/eval_methods.hpp"
#include "bezcore/limits.hpp"
#include "bezcore/loaders.hpp"
#include "bezcore/mesh_build.hpp"
#include "bezcore/render/normal_winding.hpp"
#include "bezcore/render/render_frame.hpp"
#include "bezcore/render/resolve.hpp"
#include "bezcore/render/srgb_codes.hpp"
#include "bezcore/store_rate.hpp"
#include "method_eval.hpp"  // test hooks: forward_curve
#include "standard_form.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace py = pybind11;
using namespace bezcore;

namespace {

// Hands a vector to NumPy without copying: the array owns it through a capsule.
template <typename T, typename A>
py::array_t<T> to_numpy(std::vector<T, A>&& v, std::vector<py::ssize_t> shape) {
    auto* heap = new std::vector<T, A>(std::move(v));
    py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T, A>*>(p); });
    return py::array_t<T>(shape, heap->data(), owner);
}

// A file path (or a message holding one) as the file system spells it: a name that is not
// UTF-8 keeps its bytes (surrogateescape), as os.fsdecode gives, not a UnicodeDecodeError.
py::object fs_text(const std::string& s) {
    return py::reinterpret_steal<py::object>(PyUnicode_DecodeFSDefaultAndSize(s.data(), static_cast<Py_ssize_t>(s.size())));
}

// A name read from a file (a group): UTF-8 where it is, else Latin-1 (each byte one character:
// nothing lost, and the usual encoding of older CAD exports), not a UnicodeDecodeError.
py::str name_text(const std::string& s) {
    PyObject* u = PyUnicode_DecodeUTF8(s.data(), static_cast<Py_ssize_t>(s.size()), "strict");
    if (!u) {
        PyErr_Clear();
        u = PyUnicode_DecodeLatin1(s.data(), static_cast<Py_ssize_t>(s.size()), "strict");
    }
    if (!u) throw py::error_already_set();
    return py::reinterpret_steal<py::str>(u);
}

py::dict scene_to_python(SceneData&& s) {
    py::dict out;
    out["source"] = fs_text(s.source);
    out["patch_count"] = s.patch_count;
    py::list groups;
    for (const Group& g : s.groups) {
        py::dict d;
        d["name"] = name_text(g.name);
        d["color"] = g.color;
        d["subdivision"] = g.subdivision < 0 ? py::object(py::none()) : py::object(py::int_(g.subdivision));
        d["line"] = g.line;
        groups.append(d);
    }
    out["groups"] = groups;
    py::list buckets;
    for (PatchBucket& b : s.buckets) {
        py::dict d;
        const py::ssize_t P = b.count();
        const bool tri = is_triangular(b.kind);
        d["kind"] = static_cast<int>(b.kind);
        d["degree"] = tri ? py::object(py::int_(b.degu)) : py::object(py::make_tuple(b.degu, b.degv));
        std::vector<py::ssize_t> shape = tri ? std::vector<py::ssize_t>{P, b.points_per_patch(), b.dim}
                                             : std::vector<py::ssize_t>{P, b.degu + 1, b.degv + 1, b.dim};
        d["points"] = to_numpy(std::move(b.points), shape);
        if (b.normals_per_patch() > 0) {
            d["normal_degree"] = tri ? py::object(py::int_(b.ndegu)) : py::object(py::make_tuple(b.ndegu, b.ndegv));
            std::vector<py::ssize_t> nshape = tri ? std::vector<py::ssize_t>{P, b.normals_per_patch(), 3}
                                                  : std::vector<py::ssize_t>{P, b.ndegu + 1, b.ndegv + 1, 3};
            d["normals"] = to_numpy(std::move(b.normals), nshape);
        } else {
            d["normal_degree"] = py::none();
            d["normals"] = py::none();
        }
        d["patch_index"] = to_numpy(std::move(b.patch_index), {P});
        d["group"] = to_numpy(std::move(b.group), {P});
        buckets.append(d);
    }
    out["buckets"] = buckets;
    py::list polys;
    for (Polyhedron& p : s.polyhedra) {
        py::dict d;
        const py::ssize_t nv = static_cast<py::ssize_t>(p.vertices.size() / 3);
        const py::ssize_t no = static_cast<py::ssize_t>(p.face_offsets.size());
        const py::ssize_t ni = static_cast<py::ssize_t>(p.face_indices.size());
        d["vertices"] = to_numpy(std::move(p.vertices), {nv, 3});
        d["face_offsets"] = to_numpy(std::move(p.face_offsets), {no});
        d["face_indices"] = to_numpy(std::move(p.face_indices), {ni});
        d["patch_index"] = p.patch_index;
        d["group"] = p.group;
        polys.append(d);
    }
    out["polyhedra"] = polys;
    return out;
}

LoadLimits make_limits(int max_degree, std::int64_t max_file_bytes, std::int64_t max_values) {
    LoadLimits l;
    if (max_degree < 1 || max_degree > kMaxEvalDegree)
        throw std::invalid_argument("max_degree must be between 1 and " + std::to_string(kMaxEvalDegree));
    if (max_file_bytes < 0 || max_values < 0) throw std::invalid_argument("limits must be non-negative");
    l.max_degree = max_degree;
    l.max_file_bytes = max_file_bytes;
    l.max_values = max_values;
    return l;
}

py::dict load(const std::string& path, const std::string& format, int max_degree,
              std::int64_t max_file_bytes, std::int64_t max_values) {
    LoadLimits limits = make_limits(max_degree, max_file_bytes, max_values);
    // A signal during a read (a slow pipe): Python's handlers run, as for its own reads (PEP 475);
    // one that raises (Ctrl-C's KeyboardInterrupt) ends the load with its exception.
    limits.interrupted = [] {
        py::gil_scoped_acquire hold;
        return PyErr_CheckSignals() != 0;
    };
    SceneData s;
    try {
        py::gil_scoped_release release;
        s = load_scene(path, format, limits);
    } catch (const LoadInterrupted&) {
        throw py::error_already_set();  // (the handler's exception, set by PyErr_CheckSignals)
    }
    return scene_to_python(std::move(s));
}

py::dict parse_text(const std::string& text, const std::string& format, const std::string& path,
                    int max_degree, std::int64_t max_file_bytes, std::int64_t max_values) {
    LoadLimits limits = make_limits(max_degree, max_file_bytes, max_values);
    SceneData s;
    {
        py::gil_scoped_release release;
        if (format == "bv") s = parse_bv(text, path, limits);
        else if (format == "obj") s = parse_obj(text, path, limits);
        else if (format == "off") s = parse_off(text, path, limits);
        else throw std::invalid_argument("format must be 'bv', 'obj' or 'off'");
    }
    return scene_to_python(std::move(s));
}

// Whether two dtypes are the same type in the same byte order. Not dtype::is, which compares
// the objects: an array that came through pickle (or multiprocessing) has its own float64 dtype
// object, equal to NumPy's but not the same one.
bool same_dtype(const py::dtype& a, const py::dtype& b) {
    return py::detail::npy_api::get().PyArray_EquivTypes_(a.ptr(), b.ptr());
}

// A thread count from Python: 0 (the default) to kMaxThreads.
int checked_threads(int n) {
    if (n < 0 || n > kMaxThreads)
        throw std::invalid_argument("threads must be between 0 (the default) and " + std::to_string(kMaxThreads) +
                                    ", got " + std::to_string(n));
    return n;
}

Real real_of(const py::array& a, const char* what) {
    if (same_dtype(a.dtype(), py::dtype::of<float>())) return Real::F32;
    if (same_dtype(a.dtype(), py::dtype::of<double>())) return Real::F64;
    throw std::invalid_argument(std::string(what) + " must be float32 or float64 (native byte order), got " +
                                std::string(py::str(a.dtype())));
}

void require_c_contiguous(const py::array& a, const char* what) {
    if (!(a.flags() & py::array::c_style)) throw std::invalid_argument(std::string(what) + " must be C-contiguous");
}

// A job over the control-point array `ctrl` (P x points x dim), checked against the degrees.
EvalJob job_for(const py::array& ctrl, bool triangular, int degu, int degv) {
    require_c_contiguous(ctrl, "control points");
    if (ctrl.ndim() < 2) throw std::invalid_argument("control points must be an array of patches");
    EvalJob job;
    job.ctrl = ctrl.data();
    job.ctrl_type = real_of(ctrl, "control points");
    job.patches = static_cast<long>(ctrl.shape(0));
    job.degu = degu;
    job.degv = triangular ? degu : degv;
    job.dim = static_cast<int>(ctrl.shape(ctrl.ndim() - 1));
    const long npts = triangular ? static_cast<long>(degu + 1) * (degu + 2) / 2 : static_cast<long>(degu + 1) * (degv + 1);
    if (static_cast<long>(ctrl.size()) != job.patches * npts * job.dim)
        throw std::invalid_argument("control point array does not match the degrees");
    return job;
}

Real precision_of(const std::string& p) {
    if (p == "float32") return Real::F32;
    if (p == "float64") return Real::F64;
    throw std::invalid_argument("precision must be 'float32' or 'float64'");
}

void set_method(EvalJob& job, const std::string& method, const std::string& precision) {
    job.method = method_from_name(method);
    job.precision = precision_of(precision);
}

// outputs: dict name -> writeable C-contiguous array of P x samples x 3 of the output dtype.
void evaluate(const py::array& ctrl, bool triangular, int degu, int degv, int grid,
              const py::object& params, int derivatives, bool normals, const py::dict& outputs,
              const py::object& normal_ctrl, int ndegu, int ndegv, int threads,
              const std::string& method, const std::string& precision, bool vs_reflect) {
    EvalJob job = job_for(ctrl, triangular, degu, degv);
    set_method(job, method, precision);
    job.vs_reflect = vs_reflect;
    job.grid = grid;
    py::array_t<double, py::array::c_style> par;
    if (!params.is_none()) {
        par = py::array_t<double, py::array::c_style>::ensure(params);
        if (!par) throw std::invalid_argument("parameters must be a float64 array");
        const int width = triangular ? 3 : 2;
        if (par.ndim() != 2 || par.shape(1) != width)
            throw std::invalid_argument(triangular ? "bary must have shape (K, 3)" : "uv must have shape (K, 2)");
        job.params = par.data();
        job.nparams = static_cast<long>(par.shape(0));
    }
    job.derivatives = derivatives;
    job.normals = normals;
    job.threads = checked_threads(threads);
    py::array nctrl;
    if (!normal_ctrl.is_none()) {
        nctrl = py::array::ensure(normal_ctrl);
        require_c_contiguous(nctrl, "normal control points");
        if (!same_dtype(nctrl.dtype(), ctrl.dtype())) throw std::invalid_argument("normal patches must have the dtype of the points");
        const long nn = triangular ? static_cast<long>(ndegu + 1) * (ndegu + 2) / 2 : static_cast<long>(ndegu + 1) * (ndegv + 1);
        if (static_cast<long>(nctrl.size()) != job.patches * nn * 3)
            throw std::invalid_argument("normal patch array does not match its degrees");
        job.normal_ctrl = nctrl.data();
        job.ndegu = ndegu;
        job.ndegv = triangular ? ndegu : ndegv;
    }
    const long expected = job.patches * samples_per_patch(job, triangular) * 3;
    bool first = true;
    for (auto item : outputs) {
        std::string name = py::str(item.first);
        py::array a = py::reinterpret_borrow<py::array>(item.second);
        require_c_contiguous(a, ("output '" + name + "'").c_str());
        if (!a.writeable()) throw std::invalid_argument("output '" + name + "' is read-only");
        Real r = real_of(a, ("output '" + name + "'").c_str());
        if (first) job.out_type = r;
        if (r != job.out_type) throw std::invalid_argument("all outputs must have one dtype");
        first = false;
        if (static_cast<long>(a.size()) != expected)
            throw std::invalid_argument("output '" + name + "' has " + std::to_string(a.size()) + " values, expected " + std::to_string(expected));
        void* ptr = a.mutable_data();
        if (name == "points") job.out.points = ptr;
        else if (name == "normals") job.out.normals = ptr;
        else if (name == "du") job.out.du = ptr;
        else if (name == "dv") job.out.dv = ptr;
        else if (name == "duu") job.out.duu = ptr;
        else if (name == "duv") job.out.duv = ptr;
        else if (name == "dvv") job.out.dvv = ptr;
        else throw std::invalid_argument("unknown output '" + name + "'");
    }
    if ((job.out.du || job.out.dv) && derivatives < 1) throw std::invalid_argument("du/dv need derivatives >= 1");
    if ((job.out.duu || job.out.duv || job.out.dvv) && derivatives < 2) throw std::invalid_argument("second derivatives need derivatives = 2");
    if (job.out.normals && !normals) throw std::invalid_argument("a normals output needs normals=True");
    py::gil_scoped_release release;
    if (triangular) evaluate_triangles(job);
    else evaluate_tensor(job);
}

// The checks evaluate() makes, without evaluating: for the OpenCL backend.
void check_patches(const py::array& ctrl, bool triangular, int degu, int degv) {
    EvalJob job = job_for(ctrl, triangular, degu, degv);
    py::gil_scoped_release release;
    check_evaluation(job, triangular);
}

// The a-priori error bound (absolute, max over the patches) of a method and precision.
double error_bound_py(const py::array& ctrl, bool triangular, int degu, int degv, int grid,
                      const std::string& method, const std::string& precision, const std::string& out_dtype) {
    EvalJob job = job_for(ctrl, triangular, degu, degv);
    set_method(job, method, precision);
    job.grid = grid;
    job.out_type = precision_of(out_dtype);
    py::gil_scoped_release release;
    return error_bound(job, triangular);
}

// Test hooks (bezcore._core only): one curve by forward differencing (one-sided, N-1 steps),
// and the multiplicative binomial in a precision.
py::array forward_curve_py(const py::array_t<double, py::array::c_style | py::array::forcecast>& ctrl, int N,
                           const std::string& precision) {
    if (ctrl.ndim() != 2 || ctrl.shape(0) < 2 || N < 1) throw std::invalid_argument("ctrl must be (n+1, dim), N >= 1");
    const int n = static_cast<int>(ctrl.shape(0)) - 1, dim = static_cast<int>(ctrl.shape(1));
    if (precision_of(precision) == Real::F32) {
        py::array_t<float> out({static_cast<py::ssize_t>(N), static_cast<py::ssize_t>(dim)});
        forward_curve<float>(n, dim, ctrl.data(), dim, N, false, out.mutable_data());
        return out;
    }
    py::array_t<double> out({static_cast<py::ssize_t>(N), static_cast<py::ssize_t>(dim)});
    forward_curve<double>(n, dim, ctrl.data(), dim, N, false, out.mutable_data());
    return out;
}

double binomial_mult_py(int n, int k, const std::string& precision) {
    return precision_of(precision) == Real::F32 ? static_cast<double>(f32::binomial_mult(n, k)) : f64::binomial_mult(n, k);
}

// The per-patch half of the standard-form reparametrisation for the OpenCL backend: homogeneous
// control points (P, npts, 4) -> (the nets as the core evaluates them, reparametrised where the
// corner weights differ by more than kStandardFormRatio; (P, 3) factors: active, cu, cv for
// tensor patches, active, 1/alpha, 1/beta for triangles). The kernels do the per-sample half
// (kernels/standard_form.h).
py::tuple standard_form_py(const py::array_t<double, py::array::c_style | py::array::forcecast>& ctrl, bool triangular,
                           int degu, int degv) {
    const long npts = triangular ? static_cast<long>(degu + 1) * (degu + 2) / 2 : static_cast<long>(degu + 1) * (degv + 1);
    if (ctrl.ndim() < 2 || ctrl.shape(ctrl.ndim() - 1) != 4 || ctrl.size() % (npts * 4) != 0)
        throw std::invalid_argument("ctrl must hold (P, npts, 4) homogeneous control points");
    const py::ssize_t P = ctrl.size() / (npts * 4);
    py::array_t<double> nets({P, static_cast<py::ssize_t>(npts), static_cast<py::ssize_t>(4)});
    py::array_t<double> factors({P, static_cast<py::ssize_t>(3)});
    const double* src = ctrl.data();
    double* dst = nets.mutable_data();
    double* f = factors.mutable_data();
    {
        py::gil_scoped_release release;
        std::copy(src, src + P * npts * 4, dst);
        for (py::ssize_t p = 0; p < P; ++p) {
            double* C = dst + p * npts * 4;
            if (triangular) {
                const TriStandardForm t = tri_to_standard_form(C, degu);
                f[3 * p] = t.active ? 1 : 0; f[3 * p + 1] = t.a; f[3 * p + 2] = t.b;
            } else {
                const StandardForm t = to_standard_form(C, degu, degv);
                f[3 * p] = t.active ? 1 : 0; f[3 * p + 1] = t.cu; f[3 * p + 2] = t.cv;
            }
        }
    }
    return py::make_tuple(nets, factors);
}

std::vector<double> binomials_py(int n) {
    if (n < 0 || n > 64) throw std::invalid_argument("n must be between 0 and 64");
    std::vector<double> row(n + 1);
    f64::binomial_row(n, row.data());
    return row;
}

py::dict info() {
    py::dict d;
    d["version"] = BEZCORE_VERSION;
    d["simd"] = isa_name(active_isa());
    py::list isas;
    for (Isa i : supported_isas()) isas.append(isa_name(i));
    d["simd_supported"] = isas;
    d["threads"] = default_threads();
#ifdef _OPENMP
    d["openmp"] = true;
    d["max_threads"] = omp_get_num_procs();
#else
    d["openmp"] = false;
    d["max_threads"] = 1;
#endif
    d["max_degree"] = kMaxEvalDegree;
    return d;
}

py::dict triangulate(const py::array_t<double, py::array::c_style | py::array::forcecast>& vertices,
                     const py::array_t<std::int32_t, py::array::c_style | py::array::forcecast>& offsets,
                     const py::array_t<std::int32_t, py::array::c_style | py::array::forcecast>& indices) {
    const long nv = static_cast<long>(vertices.size() / 3);
    const long nf = static_cast<long>(offsets.size()) - 1;
    for (long f = 0; f < nf; ++f)
        if (offsets.data()[f] > offsets.data()[f + 1] || offsets.data()[f + 1] > indices.size())
            throw std::invalid_argument("face offsets are not increasing within the index array");
    for (py::ssize_t i = 0; i < indices.size(); ++i)
        if (indices.data()[i] < 0 || indices.data()[i] >= nv) throw std::invalid_argument("face index out of range");
    FlatMesh m;
    {
        py::gil_scoped_release release;
        m = triangulate_polyhedron(vertices.data(), nv, offsets.data(), nf, indices.data());
    }
    py::dict d;
    const py::ssize_t V = static_cast<py::ssize_t>(m.vertices.size() / 3);
    const py::ssize_t T = static_cast<py::ssize_t>(m.triangles.size() / 3);
    d["vertices"] = to_numpy(std::move(m.vertices), {V, 3});
    d["normals"] = to_numpy(std::move(m.normals), {V, 3});
    d["triangles"] = to_numpy(std::move(m.triangles), {T, 3});
    d["face"] = to_numpy(std::move(m.face_of_triangle), {T});
    return d;
}

// `vertices`: float32, or float64 (written as doubles, and the normals with them). `path`: bytes, as
// the file system has it.
void save_mesh_py(const py::bytes& path_bytes, const py::array& vertices_in,
                  const py::object& normals, const py::array_t<std::int32_t, py::array::c_style>& triangles,
                  const py::object& patch_ids, const py::object& uv, const py::object& curvature) {
    const std::string path = path_bytes;
    MeshView v;
    py::array_t<float, py::array::c_style> vertices;
    py::array_t<double, py::array::c_style> vertices64;
    if (vertices_in.dtype().is(py::dtype::of<double>())) {
        vertices64 = py::array_t<double, py::array::c_style>::ensure(vertices_in);
        v.vertices64 = vertices64.data();
        v.nverts = static_cast<long>(vertices64.size() / 3);
    } else {
        vertices = py::array_t<float, py::array::c_style>::ensure(vertices_in);
        if (!vertices) throw std::invalid_argument("vertices must be float32 or float64");
        v.vertices = vertices.data();
        v.nverts = static_cast<long>(vertices.size() / 3);
    }
    v.triangles = triangles.data();
    v.ntris = static_cast<long>(triangles.size() / 3);
    for (py::ssize_t i = 0; i < triangles.size(); ++i)
        if (triangles.data()[i] < 0 || triangles.data()[i] >= v.nverts) throw std::invalid_argument("triangle index out of range");
    py::array_t<float, py::array::c_style> n;
    py::array_t<double, py::array::c_style> n64;  // a float64 mesh's normals, written as doubles too
    py::array_t<std::int32_t, py::array::c_style> ids;
    if (!normals.is_none() && v.vertices64) {
        n64 = normals.cast<py::array_t<double, py::array::c_style>>();
        if (n64.size() != 3 * v.nverts) throw std::invalid_argument("normals must match vertices");
        v.normals64 = n64.data();
    } else if (!normals.is_none()) {
        n = normals.cast<py::array_t<float, py::array::c_style>>();
        if (n.size() != 3 * v.nverts) throw std::invalid_argument("normals must match vertices");
        v.normals = n.data();
    }
    if (!patch_ids.is_none()) {
        ids = patch_ids.cast<py::array_t<std::int32_t, py::array::c_style>>();
        if (ids.size() != v.ntris) throw std::invalid_argument("patch_ids must match triangles");
        v.patch_ids = ids.data();
    }
    py::array_t<float, py::array::c_style> t;
    if (!uv.is_none()) {
        t = uv.cast<py::array_t<float, py::array::c_style>>();
        if (t.size() != 2 * v.nverts) throw std::invalid_argument("uv must have one (u, v) per vertex");
        v.uv = t.data();
    }
    // curvature: None or a dict of (V,) arrays gaussian, mean, k1, k2 (float32), degenerate (uint8)
    py::array_t<float, py::array::c_style> cv[4];
    py::array_t<std::uint8_t, py::array::c_style> deg;
    if (!curvature.is_none()) {
        py::dict d = curvature.cast<py::dict>();
        const char* names[4] = {"gaussian", "mean", "k1", "k2"};
        const float** slots[4] = {&v.gaussian, &v.mean, &v.k1, &v.k2};
        for (int k = 0; k < 4; ++k) {
            if (!d.contains(names[k])) throw std::invalid_argument(std::string("curvature has no '") + names[k] + "'");
            cv[k] = d[names[k]].cast<py::array_t<float, py::array::c_style>>();
            if (cv[k].size() != v.nverts)
                throw std::invalid_argument(std::string("curvature '") + names[k] + "' must have one value per vertex");
            *slots[k] = cv[k].data();
        }
        if (!d.contains("degenerate")) throw std::invalid_argument("curvature has no 'degenerate'");
        deg = d["degenerate"].cast<py::array_t<std::uint8_t, py::array::c_style>>();
        if (deg.size() != v.nverts) throw std::invalid_argument("curvature 'degenerate' must have one value per vertex");
        v.degenerate = deg.data();
    }
    py::gil_scoped_release release;
    save_mesh(path, v);
}

void fill(py::array_t<float, py::array::c_style>& buf, float value, int threads) {
    float* p = buf.mutable_data();
    std::size_t n = static_cast<std::size_t>(buf.size());
    threads = usable_threads(checked_threads(threads));
    py::gil_scoped_release release;
    parallel_fill(p, n, value, threads);
}


// --- rendering (issue 3) ---
render::Mat4 to_mat4(const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
    if (a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4) throw std::invalid_argument("matrices must be 4x4");
    render::Mat4 m;
    for (int i = 0; i < 16; ++i) m.m[i] = a.data()[i];
    return m;
}

template <typename T>
py::array_t<T, py::array::c_style> rows_of(const py::array& a, py::ssize_t cols, const char* what) {
    auto r = py::array_t<T, py::array::c_style>::ensure(a);
    if (!r || r.ndim() != (cols ? 2 : 1) || (cols && r.shape(1) != cols))
        throw std::invalid_argument(std::string(what) + " has the wrong shape or type");
    return r;
}

// Lit two-sided: triangles wound against their vertex normals get corners 1 and 2 swapped
// (render/normal_winding.hpp); the given array where none is, else a new one.
py::object wound_by_normals_py(const py::array& vertices, const py::array& normals, const py::array& triangles,
                               int threads) {
    auto V = rows_of<float>(vertices, 3, "vertices");
    auto N = rows_of<float>(normals, 3, "normals");
    auto T = rows_of<std::int32_t>(triangles, 3, "triangles");
    if (N.shape(0) != V.shape(0)) throw std::invalid_argument("mesh.normals must have one row per vertex");
    threads = checked_threads(threads);
    py::array_t<std::int32_t> out({T.shape(0), static_cast<py::ssize_t>(3)});
    std::size_t swapped = 0;
    {
        py::gil_scoped_release release;
        std::copy(T.data(), T.data() + T.size(), out.mutable_data());
        swapped = render::wind_by_normals(V.data(), N.data(), static_cast<std::size_t>(V.shape(0)), out.mutable_data(),
                                          static_cast<std::size_t>(T.shape(0)), threads);
    }
    return swapped ? py::object(out) : py::object(T);
}

py::dict render_frame_py(const py::array& vertices, const py::array& normals, const py::array& triangles,
                         const py::array& tri_material, const py::array& tri_patch, const py::array& materials,
                         int width, int height, const py::array_t<double>& view, const py::array_t<double>& proj,
                         const py::list& lights, const py::list& shadows, const py::dict& opt,
                         const py::object& uv) {
    auto V = rows_of<float>(vertices, 3, "vertices");
    auto N = rows_of<float>(normals, 3, "normals");
    auto T = rows_of<std::int32_t>(triangles, 3, "triangles");
    auto TM = rows_of<std::int32_t>(tri_material, 0, "tri_material");
    auto TP = rows_of<std::int32_t>(tri_patch, 0, "tri_patch");
    auto M = rows_of<float>(materials, render::kMaterialFloats, "materials");
    if (N.shape(0) != V.shape(0) || TM.shape(0) != T.shape(0) || TP.shape(0) != T.shape(0))
        throw std::invalid_argument("mesh arrays disagree in length");
    py::array_t<float, py::array::c_style> UV;
    if (!uv.is_none()) {
        UV = rows_of<float>(uv.cast<py::array>(), 2, "uv");
        if (UV.shape(0) != V.shape(0)) throw std::invalid_argument("uv must have one row per vertex");
    }
    render::RenderJob job;
    job.vertices = V.data();
    job.normals = N.data();
    job.uv = uv.is_none() ? nullptr : UV.data();
    job.nvertices = static_cast<std::size_t>(V.shape(0));
    job.triangles = T.data();
    job.tri_material = TM.data();
    job.tri_patch = TP.data();
    job.ntriangles = static_cast<std::size_t>(T.shape(0));
    job.materials = M.data();
    job.nmaterials = static_cast<std::size_t>(M.shape(0));
    job.width = width;
    job.height = height;
    job.view = to_mat4(view);
    job.proj = to_mat4(proj);
    for (const auto& item : lights) {
        py::dict d = item.cast<py::dict>();
        render::Light l;
        l.type = d["type"].cast<int>();
        auto vec = d["vec"].cast<std::vector<double>>();
        auto col = d["color"].cast<std::vector<double>>();
        if (vec.size() != 3 || col.size() != 3) throw std::invalid_argument("light vectors need 3 values");
        for (int j = 0; j < 3; ++j) {
            l.vec[j] = vec[j];
            l.color[j] = col[j];
        }
        l.shadow = d["shadow"].cast<int>();
        job.lights.push_back(l);
    }
    for (const auto& item : shadows) {
        py::dict d = item.cast<py::dict>();
        render::ShadowSpec s;
        s.size = d["size"].cast<int>();
        s.world_to_clip = to_mat4(d["world_to_clip"].cast<py::array_t<double>>());
        s.view_to_clip = to_mat4(d["view_to_clip"].cast<py::array_t<double>>());
        s.texel_world = d["texel_world"].cast<double>();
        s.z_per_world = d["z_per_world"].cast<double>();
        s.perspective = d["perspective"].cast<bool>();
        s.near = d["near"].cast<double>();
        s.tan_half = d["tan_half"].cast<double>();
        job.shadows.push_back(s);
    }
    auto amb = opt["ambient"].cast<std::vector<double>>();
    auto bg = opt["background"].cast<std::vector<double>>();
    if (amb.size() != 3 || bg.size() != 3) throw std::invalid_argument("ambient and background need 3 values");
    for (int j = 0; j < 3; ++j) {
        job.ambient[j] = amb[j];
        job.background[j] = bg[j];
    }
    job.two_sided = opt["two_sided"].cast<bool>();
    job.pcf = opt["pcf"].cast<int>();
    job.bias_constant = opt["bias_constant"].cast<double>();
    job.bias_slope = opt["bias_slope"].cast<double>();
    job.ssao = opt["ssao"].cast<bool>();
    job.ssao_samples = opt["ssao_samples"].cast<int>();
    job.ssao_radius = opt["ssao_radius"].cast<double>();
    job.ssao_bias = opt["ssao_bias"].cast<double>();
    job.blur_radius = opt["blur_radius"].cast<int>();
    job.ssao_half = opt["ssao_half"].cast<bool>();
    job.threads = checked_threads(opt["threads"].cast<int>());

    render::RenderResult r;
    {
        py::gil_scoped_release release;
        r = render::render_frame(job);
    }
    const py::ssize_t H = r.height, W = r.width;
    py::dict out;
    out["depth"] = to_numpy(std::move(r.depth), {H, W});
    out["position"] = to_numpy(std::move(r.position), {H, W, 3});
    out["normal"] = to_numpy(std::move(r.normal), {H, W, 3});
    out["albedo"] = to_numpy(std::move(r.albedo), {H, W, 3});
    out["patch_id"] = to_numpy(std::move(r.patch_id), {H, W});
    out["uv"] = to_numpy(std::move(r.uv), {H, W, 2});
    out["material"] = to_numpy(std::move(r.material), {H, W});
    out["ao"] = r.ao.empty() ? py::object(py::none()) : py::object(to_numpy(std::move(r.ao), {H, W}));
    out["shadow"] = to_numpy(std::move(r.shadow), {H, W});
    out["lit"] = to_numpy(std::move(r.lit), {H, W, 3});
    out["rgb"] = to_numpy(std::move(r.rgb), {H, W, 3});
    py::list maps;
    for (std::size_t i = 0; i < r.shadow_maps.size(); ++i) {
        const py::ssize_t S = job.shadows[i].size;
        maps.append(to_numpy(std::move(r.shadow_maps[i]), {S, S}));
    }
    out["shadow_maps"] = maps;
    py::list timings;
    for (auto& t : r.timings_ms) timings.append(py::make_tuple(t.first, t.second));
    out["timings"] = timings;
    out["raster_triangles"] = r.raster_triangles;
    out["covered_pixels"] = r.covered_pixels;
    return out;
}

// A bucket's control points and degrees (checked by job_for) as the tessellator's batch.
void batch_shape(TessBatch& b, const py::array_t<double, py::array::c_style>& c, const EvalJob& shape, bool triangular,
                 int degu, int degv) {
    b.ctrl = c.data();
    b.patches = shape.patches;
    b.degu = degu;
    b.degv = triangular ? degu : degv;
    b.dim = shape.dim;
    b.triangular = triangular;
}

// One bucket tessellated adaptively. `camera`: None (world tolerance) or a dict with
// world_to_view, world_to_clip (4x4), near, f_px, tan_x, tan_y, tolerance_px, eye.
py::dict tessellate_adaptive_py(const py::array& ctrl, bool triangular, int degu, int degv,
                                const py::object& normal_ctrl, int ndegu, int ndegv, const py::object& camera,
                                double tolerance, int max_level, bool cull_frustum, bool cull_backface,
                                bool coarse_off_view, double off_view_tolerance, int split, int threads,
                                bool float64, bool screen_numerators, const py::object& joined,
                                const py::object& corner_moves) {
    auto c = py::array_t<double, py::array::c_style>::ensure(ctrl);
    if (!c) throw std::invalid_argument("control points must be a float64 array");
    EvalJob shape = job_for(c, triangular, degu, degv);
    TessBatch batch;
    py::array_t<std::int32_t, py::array::c_style> side_curve, degree;
    py::array_t<double, py::array::c_style> points;
    if (!joined.is_none()) {  // join_sides' (side curve, degrees, points) for this bucket
        const py::tuple t = joined.cast<py::tuple>();
        if (t.size() != 3) throw std::invalid_argument("joined sides must be (side curves, degrees, points)");
        side_curve = py::array_t<std::int32_t, py::array::c_style>::ensure(t[0]);
        degree = py::array_t<std::int32_t, py::array::c_style>::ensure(t[1]);
        points = py::array_t<double, py::array::c_style>::ensure(t[2]);
        if (!side_curve || !degree || !points || side_curve.ndim() != 2 || side_curve.shape(0) != shape.patches ||
            side_curve.shape(1) != 4 || degree.ndim() != 1 || points.ndim() != 3 || points.shape(0) != degree.shape(0) ||
            points.shape(1) < 2 || points.shape(2) != 3)
            throw std::invalid_argument("joined sides must be (P, 4) int32 curve indices, (J,) int32 degrees and "
                                        "(J, D + 1, 3) float64 points");
        batch.side_curve = side_curve.data();
        batch.curve_degree = degree.data();
        batch.curve_points = points.data();
        batch.curves = static_cast<long>(degree.shape(0));
        batch.curve_max_degree = static_cast<int>(points.shape(1)) - 1;
    }
    py::array_t<double, py::array::c_style> moves;
    if (!corner_moves.is_none()) {  // join_sides' corner moves, (M, 2, 3) sorted by their first point
        moves = py::array_t<double, py::array::c_style>::ensure(corner_moves);
        if (!moves || moves.ndim() != 3 || moves.shape(1) != 2 || moves.shape(2) != 3)
            throw std::invalid_argument("corner moves must be (M, 2, 3) float64 points");
        const double* m = moves.data();
        for (py::ssize_t i = 0; i < moves.shape(0); ++i) {
            for (int k = 0; k < 6; ++k)
                if (!std::isfinite(m[i * 6 + k])) throw std::invalid_argument("corner moves must be finite");
            if (i > 0 && !point_order(m + (i - 1) * 6, m + i * 6))
                throw std::invalid_argument("corner moves must be sorted by their first point, each once");
        }
        batch.corner_moves = m;
        batch.corner_move_count = static_cast<long>(moves.shape(0));
    }
    batch_shape(batch, c, shape, triangular, degu, degv);
    py::array_t<double, py::array::c_style> nc;
    if (!normal_ctrl.is_none()) {
        nc = py::array_t<double, py::array::c_style>::ensure(normal_ctrl);
        if (!nc) throw std::invalid_argument("normal patches must be a float64 array");
        const long nn = triangular ? static_cast<long>(ndegu + 1) * (ndegu + 2) / 2 : static_cast<long>(ndegu + 1) * (ndegv + 1);
        if (static_cast<long>(nc.size()) != batch.patches * nn * 3)
            throw std::invalid_argument("normal patch array does not match its degrees");
        batch.normal_ctrl = nc.data();
        batch.ndegu = ndegu;
        batch.ndegv = triangular ? ndegu : ndegv;
    }
    TessView view;
    if (!camera.is_none()) {
        py::dict cam = camera.cast<py::dict>();
        view.has_camera = true;
        auto mat = [&](const char* key, double* out) {
            auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(cam[key]);
            if (!a || a.size() != 16) throw std::invalid_argument(std::string(key) + " must be a 4x4 matrix");
            for (int i = 0; i < 16; ++i) out[i] = a.data()[i];
        };
        mat("world_to_view", view.world_to_view);
        mat("world_to_clip", view.world_to_clip);
        view.near = cam["near"].cast<double>();
        view.f_px = cam["f_px"].cast<double>();
        view.tan_x = cam["tan_x"].cast<double>();
        view.tan_y = cam["tan_y"].cast<double>();
        view.tolerance_px = cam["tolerance_px"].cast<double>();
        auto eye = cam["eye"].cast<std::vector<double>>();
        if (eye.size() != 3) throw std::invalid_argument("eye must have 3 components");
        for (int i = 0; i < 3; ++i) view.eye[i] = eye[i];
    } else {
        view.tolerance_world = tolerance;
    }
    TessOptions opt;
    opt.max_level = max_level;
    opt.cull_frustum = cull_frustum;
    opt.cull_backface = cull_backface;
    opt.coarse_off_view = coarse_off_view;
    opt.off_view_tolerance = off_view_tolerance;
    opt.split = split;
    opt.float64 = float64;
    opt.screen_numerators = screen_numerators;
    opt.threads = checked_threads(threads);
    TessResult r;
    {
        py::gil_scoped_release release;
        r = tessellate_adaptive(batch, view, opt);
    }
    const py::ssize_t V = static_cast<py::ssize_t>(r.vertices.size() / 3), T = static_cast<py::ssize_t>(r.patch.size());
    const py::ssize_t P = static_cast<py::ssize_t>(batch.patches);
    py::dict d;
    if (float64) {  // (an empty batch's arrays are empty in both precisions)
        d["vertices"] = to_numpy(std::move(r.vertices.f64), {V, 3});
        d["normals"] = to_numpy(std::move(r.normals.f64), {V, 3});
    } else {
        d["vertices"] = to_numpy(std::move(r.vertices.f32), {V, 3});
        d["normals"] = to_numpy(std::move(r.normals.f32), {V, 3});
    }
    d["uv"] = to_numpy(std::move(r.uv), {V, 2});
    d["triangles"] = to_numpy(std::move(r.triangles), {T, 3});
    d["patch"] = to_numpy(std::move(r.patch), {T});
    d["edge_levels"] = to_numpy(std::move(r.edge_levels), {P, 4});
    d["interior_levels"] = to_numpy(std::move(r.interior_levels), {P, 2});
    d["uniform_levels"] = to_numpy(std::move(r.uniform_levels), {P});
    d["culled_frustum"] = r.culled_frustum;
    d["culled_backface"] = r.culled_backface;
    d["near_clamped"] = r.near_clamped;
    d["capped"] = r.capped;
    d["unbounded"] = r.unbounded;
    d["strips_uncertified"] = r.strips_uncertified;
    d["max_level"] = r.max_level_used;
    d["sub_patches_kept"] = r.kept;
    d["back_faces_dropped"] = r.back_faces_dropped;
    return d;
}

// join_sides over the buckets (ctrl, triangular, degu, degv) of a scene: per bucket None or
// (side curves (P, 4) int32, degrees (J,) int32, points (J, D + 1, 3) float64) for
// tessellate_adaptive; the joins, (J, 7) int64 rows (bucket, patch, side, the curve's bucket,
// patch and side, opposite); the widest gap, in scene units and over the curve's size; the
// corner moves, (M, 2, 3) float64 (from, to), for tessellate_adaptive's every bucket.
py::tuple join_sides_py(const py::list& buckets, double tolerance) {
    std::vector<py::array_t<double, py::array::c_style>> keep;
    std::vector<TessBatch> batches;
    for (const py::handle& item : buckets) {
        const py::tuple t = item.cast<py::tuple>();
        auto c = py::array_t<double, py::array::c_style>::ensure(t[0]);
        if (!c) throw std::invalid_argument("control points must be a float64 array");
        const bool triangular = t[1].cast<bool>();
        const int degu = t[2].cast<int>(), degv = t[3].cast<int>();
        TessBatch b;
        batch_shape(b, c, job_for(c, triangular, degu, degv), triangular, degu, degv);
        batches.push_back(b);
        keep.push_back(std::move(c));
    }
    JoinReport report;
    std::vector<JoinedSides> joined;
    {
        py::gil_scoped_release release;
        joined = join_sides(batches, tolerance, report);
    }
    py::list out;
    for (std::size_t i = 0; i < joined.size(); ++i) {
        if (joined[i].degree.empty()) {
            out.append(py::none());
            continue;
        }
        const py::ssize_t P = batches[i].patches, D = joined[i].max_degree;
        const py::ssize_t J = static_cast<py::ssize_t>(joined[i].degree.size());
        out.append(py::make_tuple(to_numpy(std::move(joined[i].curve), {P, 4}), to_numpy(std::move(joined[i].degree), {J}),
                                  to_numpy(std::move(joined[i].points), {J, D + 1, 3})));
    }
    std::vector<std::int64_t> rows;
    for (const SideJoin& j : report.joins)
        for (std::int64_t x : {std::int64_t(j.batch), std::int64_t(j.patch), std::int64_t(j.side), std::int64_t(j.curve_batch),
                               std::int64_t(j.curve_patch), std::int64_t(j.curve_side), std::int64_t(j.opposite)})
            rows.push_back(x);
    const py::ssize_t J = static_cast<py::ssize_t>(report.joins.size());
    const py::ssize_t M = static_cast<py::ssize_t>(report.corner_moves.size() / 6);
    return py::make_tuple(out, to_numpy(std::move(rows), {J, 7}), report.gap, report.gap_ratio,
                          to_numpy(std::move(report.corner_moves), {M, 2, 3}));
}

py::array_t<std::int32_t> raster_coverage_py(const py::array& xy, int width, int height, int threads) {
    auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(xy);
    if (!a || a.ndim() != 3 || a.shape(1) != 3 || a.shape(2) != 2)
        throw std::invalid_argument("triangles must be (T, 3, 2) pixel coordinates");
    const std::size_t T = static_cast<std::size_t>(a.shape(0));
    threads = checked_threads(threads);
    std::vector<std::int32_t> c;
    {
        py::gil_scoped_release release;
        c = render::raster_coverage(a.data(), T, width, height, threads);
    }
    return to_numpy(std::move(c), {height, width});
}
// The 8-bit sRGB codes of linear values, any shape (render/srgb_codes.hpp): the composite's own.
py::array_t<std::uint8_t> srgb_codes_py(const py::array_t<double, py::array::c_style | py::array::forcecast>& linear) {
    std::vector<py::ssize_t> shape(linear.shape(), linear.shape() + linear.ndim());
    py::array_t<std::uint8_t> out(shape);
    const double* in = linear.data();
    std::uint8_t* o = out.mutable_data();
    const render::SrgbCodes& codes = render::srgb_codes();
    for (py::ssize_t i = 0; i < linear.size(); ++i) o[i] = codes.code(in[i]);
    return out;
}

// A supersampled image (factor H, factor W, 3) uint8, averaged to (H, W, 3) (render/resolve.hpp);
// with a `covered` mask (factor H, factor W) bool, the pair (image, alpha).
py::object resolve_samples_py(const py::array& samples, int factor, bool as_light, int threads,
                              const py::object& covered) {
    if (!samples.dtype().is(py::dtype::of<std::uint8_t>()))  // (not cast: floats 0..1 would become 0)
        throw std::invalid_argument("samples must be an (H, W, 3) uint8 image");
    auto a = py::array_t<std::uint8_t, py::array::c_style>::ensure(samples);
    if (!a || a.ndim() != 3 || a.shape(2) != 3)
        throw std::invalid_argument("samples must be an (H, W, 3) uint8 image");
    if (factor < 1 || a.shape(0) % factor || a.shape(1) % factor)
        throw std::invalid_argument("the image's sides must be multiples of the factor (at least 1)");
    const int height = static_cast<int>(a.shape(0) / factor), width = static_cast<int>(a.shape(1) / factor);
    threads = checked_threads(threads);
    py::array_t<std::uint8_t> out({static_cast<py::ssize_t>(height), static_cast<py::ssize_t>(width),
                                   static_cast<py::ssize_t>(3)});
    const bool masked = !covered.is_none();
    py::array_t<bool, py::array::c_style> mask;
    py::array_t<std::uint8_t> alpha;
    if (masked) {
        if (!py::isinstance<py::array>(covered) || !py::array(covered).dtype().is(py::dtype::of<bool>()))
            throw std::invalid_argument("covered must be a bool mask of the samples");
        mask = py::array_t<bool, py::array::c_style>::ensure(covered);
        if (!mask || mask.ndim() != 2 || mask.shape(0) != a.shape(0) || mask.shape(1) != a.shape(1))
            throw std::invalid_argument("covered must be an (H, W) bool mask of the samples");
        alpha = py::array_t<std::uint8_t>({static_cast<py::ssize_t>(height), static_cast<py::ssize_t>(width)});
    }
    {
        py::gil_scoped_release release;
        render::resolve_samples(a.data(), width, height, factor, as_light, out.mutable_data(), threads,
                                masked ? reinterpret_cast<const std::uint8_t*>(mask.data()) : nullptr,
                                masked ? alpha.mutable_data() : nullptr);
    }
    if (masked) return py::make_tuple(out, alpha);
    return std::move(out);
}
}  // namespace

PYBIND11_MODULE(_core, m) {
    m.doc() = "bezcore's C++ core (use the bezcore package, not this module)";
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const ParseError& e) {
            py::object cls = py::module_::import("bezcore.errors").attr("ParseError");
            py::object exc = cls(fs_text(e.what()), fs_text(e.path), e.line, e.column, e.expected, e.found);
            PyErr_SetObject(cls.ptr(), exc.ptr());
        } catch (const EvaluationError& e) {
            py::object cls = py::module_::import("bezcore.errors").attr("EvaluationError");
            PyErr_SetObject(cls.ptr(), cls(e.what()).ptr());
        } catch (const FileError& e) {
            // OSError(errno, message, filename): the subclass errno picks (FileNotFoundError, ...)
            py::object name = fs_text(e.path);
            py::object exc = py::reinterpret_borrow<py::object>(PyExc_OSError)(e.error_number, e.what(), name);
            PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(exc.ptr())), exc.ptr());
        }
    });
    m.def("load", &load, py::arg("path"), py::arg("format"), py::arg("max_degree"),
          py::arg("max_file_bytes"), py::arg("max_values"));
    m.def("parse_text", &parse_text, py::arg("text"), py::arg("format"), py::arg("path"),
          py::arg("max_degree"), py::arg("max_file_bytes"), py::arg("max_values"));
    m.def("evaluate", &evaluate, py::arg("ctrl"), py::arg("triangular"), py::arg("degu"), py::arg("degv"),
          py::arg("grid"), py::arg("params"), py::arg("derivatives"), py::arg("normals"), py::arg("outputs"),
          py::arg("normal_ctrl"), py::arg("ndegu"), py::arg("ndegv"), py::arg("threads"),
          py::arg("method") = "bernstein", py::arg("precision") = "float64", py::arg("vs_reflect") = true);
    m.def("error_bound", &error_bound_py, py::arg("ctrl"), py::arg("triangular"), py::arg("degu"), py::arg("degv"),
          py::arg("grid"), py::arg("method"), py::arg("precision"), py::arg("out_dtype"));
    m.def("_forward_curve", &forward_curve_py, py::arg("ctrl"), py::arg("N"), py::arg("precision"));
    m.def("_binomial_mult", &binomial_mult_py, py::arg("n"), py::arg("k"), py::arg("precision"));
    m.def("_binomials", &binomials_py, py::arg("n"));
    m.def("_standard_form", &standard_form_py, py::arg("ctrl"), py::arg("triangular"), py::arg("degu"), py::arg("degv"));
    m.def("check_patches", &check_patches, py::arg("ctrl"), py::arg("triangular"), py::arg("degu"), py::arg("degv"));
    m.def("info", &info);
    m.def("set_simd", &set_isa, py::arg("name"));
    m.def(
        "set_num_threads", [](int n) { set_default_threads(n <= 0 ? 0 : checked_threads(n)); }, py::arg("n"));
    m.def("triangulate_polyhedron", &triangulate, py::arg("vertices"), py::arg("face_offsets"), py::arg("face_indices"));
    m.def("save_mesh", &save_mesh_py, py::arg("path"), py::arg("vertices"), py::arg("normals"),
          py::arg("triangles"), py::arg("patch_ids"), py::arg("uv") = py::none(), py::arg("curvature") = py::none());
    m.def("parallel_fill", &fill, py::arg("buffer"), py::arg("value"), py::arg("threads"));
    m.def("wound_by_normals", &wound_by_normals_py, py::arg("vertices"), py::arg("normals"), py::arg("triangles"),
          py::arg("threads"));
    m.def("render_frame", &render_frame_py, py::arg("vertices"), py::arg("normals"), py::arg("triangles"),
          py::arg("tri_material"), py::arg("tri_patch"), py::arg("materials"), py::arg("width"), py::arg("height"),
          py::arg("view"), py::arg("proj"), py::arg("lights"), py::arg("shadows"), py::arg("options"),
          py::arg("uv") = py::none());
    m.def("render_pool_bytes", &render::pixel_pool_bytes,
          "Bytes of freed frame buffers kept for reuse by the next frame (at most render_pool_limit()).");
    m.def("render_pool_set_limit", &render::pixel_pool_set_limit, py::arg("bytes"),
          "The most the pool keeps (never under 512 MiB); blocks past a lowered limit are freed. Returns it.");
    m.def("render_pool_limit", &render::pixel_pool_limit, "The most the pool keeps now.");
    m.def("render_pool_trim", &render::pixel_pool_trim, "Frees the frame buffers kept for reuse.");
    m.def("tessellate_adaptive", &tessellate_adaptive_py, py::arg("ctrl"), py::arg("triangular"), py::arg("degu"),
          py::arg("degv"), py::arg("normal_ctrl"), py::arg("ndegu"), py::arg("ndegv"), py::arg("camera"),
          py::arg("tolerance"), py::arg("max_level"), py::arg("cull_frustum"), py::arg("cull_backface"),
          py::arg("coarse_off_view"), py::arg("off_view_tolerance"), py::arg("split"), py::arg("threads"),
          py::arg("float64") = false, py::arg("screen_numerators") = false, py::arg("joined") = py::none(),
          py::arg("corner_moves") = py::none());
    m.def("join_sides", &join_sides_py, py::arg("buckets"), py::arg("tolerance"));
    m.def("srgb_codes", &srgb_codes_py, py::arg("linear"));
    m.def("resolve_samples", &resolve_samples_py, py::arg("samples"), py::arg("factor"), py::arg("as_light"),
          py::arg("threads"), py::arg("covered") = py::none());
    m.def("raster_coverage", &raster_coverage_py, py::arg("triangles"), py::arg("width"), py::arg("height"),
          py::arg("threads"));
}
