"""Exact rational references (fractions.Fraction) for Bezier evaluation."""
from fractions import Fraction
from math import comb


def bernstein(n, i, t):
    if i < 0 or i > n:
        return Fraction(0)
    return comb(n, i) * t**i * (1 - t) ** (n - i)


def dbernstein(n, i, t, order):
    """order-th derivative of B_i^n at t, exactly."""
    if order == 0:
        return bernstein(n, i, t)
    return n * (dbernstein(n - 1, i - 1, t, order - 1) - dbernstein(n - 1, i, t, order - 1)) if n > 0 else Fraction(0)


def tensor_point(P, u, v, du=0, dv=0):
    """Exact d^(du+dv) S / du^du dv^dv of a polynomial tensor patch P[a][b][c] (any numbers)."""
    m, n = len(P) - 1, len(P[0]) - 1
    dim = len(P[0][0])
    out = [Fraction(0)] * dim
    bu = [dbernstein(m, a, u, du) for a in range(m + 1)]
    bv = [dbernstein(n, b, v, dv) for b in range(n + 1)]
    for a in range(m + 1):
        for b in range(n + 1):
            w = bu[a] * bv[b]
            if w:
                for c in range(dim):
                    out[c] += w * Fraction(P[a][b][c])
    return out


def tri_index(j, k, d):
    return k * (d + 1) - k * (k - 1) // 2 + j


def triangle_point(P, d, u, v, w):
    """Exact point of a triangular patch in BezierView order at barycentric (u, v, w)."""
    from math import factorial

    dim = len(P[0])
    out = [Fraction(0)] * dim
    for k in range(d + 1):
        for j in range(d + 1 - k):
            i = d - j - k
            b = Fraction(factorial(d), factorial(i) * factorial(j) * factorial(k)) * u**i * v**j * w**k
            for c in range(dim):
                out[c] += b * Fraction(P[tri_index(j, k, d)][c])
    return out
