// Bezier nets cut at parameter 1/2 (net_split.hpp).
#include "net_split.hpp"

#include <algorithm>
#include <stdexcept>

#include "bezcore/limits.hpp"

namespace bezcore::tess {

namespace {
// The steps of halve_curve with the dimension known to the compiler (the bounds' homogeneous
// points, 4, take nearly all of them): the same operations in the same order, so the same bits.
template <int Dim>
void halve_fixed(const double* c, int n, long stride, double* left, double* right) {
    double t[(kMaxEvalDegree + 1) * Dim];
    for (int i = 0; i <= n; ++i)
        for (int e = 0; e < Dim; ++e) t[i * Dim + e] = c[i * stride + e];
    for (int r = 0; r <= n; ++r) {
        for (int e = 0; e < Dim; ++e) {
            left[r * stride + e] = t[e];
            right[(n - r) * stride + e] = t[(n - r) * Dim + e];
        }
        for (int i = 0; i + r < n; ++i)
            for (int e = 0; e < Dim; ++e) t[i * Dim + e] = (t[i * Dim + e] + t[(i + 1) * Dim + e]) * 0.5;
    }
}
}  // namespace

void halve_curve(const double* c, int n, long stride, int dim, double* left, double* right) {
    switch (dim) {
        case 1: return halve_fixed<1>(c, n, stride, left, right);
        case 2: return halve_fixed<2>(c, n, stride, left, right);
        case 3: return halve_fixed<3>(c, n, stride, left, right);
        case 4: return halve_fixed<4>(c, n, stride, left, right);
        default: throw std::invalid_argument("halve_curve takes points of 1 to 4 coordinates");
    }
}

// GCC on x86-64 glibc: a copy for the widest vectors the CPU has, chosen when the library loads
// (an ifunc; BEZCORE_SIMD and set_simd do not reach it, and need not: the same IEEE additions
// and halvings in any width, no contraction, so the same bits). Not with clang, which ignores
// the attribute on a function declared in a header, nor where there is no ifunc (musl, MinGW,
// macOS): the baseline copy there.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__ELF__) && defined(__GLIBC__)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
void halve_rows(const double* c, int n, long width, double* left, double* right) {
    // In place in `right`: after step r its row n - r is final (later steps change only the rows
    // before it), which is right's row n - r.
    if (c != right) std::copy(c, c + (n + 1) * width, right);
    for (int r = 0; r <= n; ++r) {
        std::copy(right, right + width, left + r * width);
        for (int i = 0; i + r < n; ++i) {
            double* __restrict a = right + i * width;
            const double* __restrict b = right + (i + 1) * width;
            for (long e = 0; e < width; ++e) a[e] = (a[e] + b[e]) * 0.5;
        }
    }
}

void quarter_rows(const double* c, int n, long width, double* out) {
    const long piece = (n + 1) * width;
    halve_rows(c, n, width, out, out + 2 * piece);
    halve_rows(out, n, width, out, out + piece);
    halve_rows(out + 2 * piece, n, width, out + 2 * piece, out + 3 * piece);
}

void transpose_points(const double* in, int rows, int cols, int dim, double* out) {
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c)
            std::copy(in + (static_cast<long>(r) * cols + c) * dim, in + (static_cast<long>(r) * cols + c + 1) * dim,
                      out + (static_cast<long>(c) * rows + r) * dim);
}

void quarter_net(const double* net, int m, int n, int dim, double* out) {
    const long size = static_cast<long>(m + 1) * (n + 1) * dim;
    std::vector<double> strips(4 * size), across(size), parts(4 * size);
    quarter_rows(net, m, static_cast<long>(n + 1) * dim, strips.data());
    for (int pu = 0; pu < 4; ++pu) {
        transpose_points(strips.data() + pu * size, m + 1, n + 1, dim, across.data());
        quarter_rows(across.data(), n, static_cast<long>(m + 1) * dim, parts.data());
        for (int pv = 0; pv < 4; ++pv)
            transpose_points(parts.data() + pv * size, n + 1, m + 1, dim, out + (pu * 4 + pv) * size);
    }
}

namespace {

// One net of degree (m, n) into its four halves, out[(a * 2 + b) * count * dim ..] for the half
// a along u and b along v: every column cut along u, then every row of each half along v.
void quarter(const double* net, int m, int n, int dim, double* out) {
    const long count = static_cast<long>(m + 1) * (n + 1), row = static_cast<long>(n + 1) * dim;
    std::vector<double> halves(2 * count * dim);
    for (int b = 0; b <= n; ++b)
        halve_curve(net + b * dim, m, row, dim, halves.data() + b * dim, halves.data() + count * dim + b * dim);
    for (int a = 0; a < 2; ++a)
        for (int i = 0; i <= m; ++i) {
            const double* src = halves.data() + a * count * dim + i * row;
            halve_curve(src, n, dim, dim, out + (a * 2) * count * dim + i * row, out + (a * 2 + 1) * count * dim + i * row);
        }
}

}  // namespace

std::vector<double> split_tensor_nets(const double* ctrl, long P, int m, int n, int dim, int k) {
    if (k < 1 || k > 64 || (k & (k - 1)) != 0) throw std::invalid_argument("split must be a power of two from 1 to 64");
    if (m < 1 || n < 1 || m > kMaxEvalDegree || n > kMaxEvalDegree || dim < 1 || dim > 4)
        throw std::invalid_argument("split_tensor_nets: bad degrees or dimension");
    const long size = static_cast<long>(m + 1) * (n + 1) * dim;
    // nets[(i * side + j) * size ..]: the side x side sub-patches of one patch so far
    std::vector<double> out(P * k * k * size), nets, next;
    for (long p = 0; p < P; ++p) {
        nets.assign(ctrl + p * size, ctrl + (p + 1) * size);
        for (int side = 1; side < k; side *= 2) {
            next.assign(nets.size() * 4, 0.0);
            std::vector<double> four(4 * size);
            for (int i = 0; i < side; ++i)
                for (int j = 0; j < side; ++j) {
                    quarter(nets.data() + (i * side + j) * size, m, n, dim, four.data());
                    for (int a = 0; a < 2; ++a)
                        for (int b = 0; b < 2; ++b) {
                            const long to = ((2 * i + a) * (2 * side) + (2 * j + b)) * size;
                            std::copy(four.begin() + (a * 2 + b) * size, four.begin() + (a * 2 + b + 1) * size, next.begin() + to);
                        }
                }
            nets.swap(next);
        }
        std::copy(nets.begin(), nets.end(), out.begin() + p * k * k * size);
    }
    return out;
}

}  // namespace bezcore::tess
