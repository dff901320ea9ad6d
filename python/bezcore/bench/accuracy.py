"""Speed against accuracy for every evaluation method (``bezcore bench accuracy``).

Chart 1: throughput (points/s) against the max error, one marker per method x precision x
degree, all measured in one run: random patches of degree (d, d) in [-1, 1] (float32
representable) on a 32x32 grid, float64 outputs, best of `repeat` runs taken round robin. The error is relative
to the control-point scale max|b|; the reference for these bulk points is compensated de
Casteljau in float64, itself checked against exact `fractions.Fraction` values on a sample of
points per degree (the check's worst error is recorded in the JSON).

Chart 2: relative error against the condition number cond = sum|b_j| B_j(s) / |p(s)| from 1 to
1e35, per method and precision, with each method's a-priori bound drawn as a line. Points: the
Bernstein forms of (s-1)(s-3/4)^7 (s = 3/4 - 1.3^-j and s in [0, 1/2]) and of
prod_{j=1..20}(s - j/20) at s = (2j-1)/72, lifted to patches; reference and cond exact
(Fraction evaluation of the same float coefficients at the same float s).
"""
from __future__ import annotations

import json
import numbers
import os
import platform
import time
from fractions import Fraction
from math import comb

import numpy as np

from ..atomic_write import replacing
from ..errors import BezcoreError
from ..evaluation import evaluate
from ..info import info

METHODS = ("bernstein", "decasteljau", "horner", "vs", "forward", "compensated")
COND_METHODS = ("bernstein", "decasteljau", "horner", "vs", "compensated")  # forward: grids only
UNIT = {"float32": 2.0**-24, "float64": 2.0**-53}
GRID = 32
MARKERS = {"bernstein": "o", "decasteljau": "s", "horner": "^", "vs": "D", "forward": "v", "compensated": "*"}
COLORS = {"bernstein": "C0", "decasteljau": "C1", "horner": "C2", "vs": "C3", "forward": "C4", "compensated": "C5"}


def gamma(k, u):
    return k * u / (1 - k * u)


def bound_factor(method, n, u):
    """Relative a-priori bound as a function of cond (docs/METHODS.md), total degree n."""
    if method == "decasteljau":
        return lambda c: gamma(3 * n, u) * c
    if method == "bernstein":
        return lambda c: gamma(3 * n + 2, u) * c
    if method == "vs":
        return lambda c: gamma(4 * n + 2, u) * c  # the strict count (docs/METHODS.md)
    if method == "compensated":
        return lambda c: u + 2 * gamma(3 * n, u) ** 2 * c
    return None  # Horner's bound depends on the power-basis coefficients, not on cond


def _exact_tensor(P, u, v):
    m, n = P.shape[0] - 1, P.shape[1] - 1
    fu, fv = Fraction(float(u)), Fraction(float(v))
    bu = [comb(m, a) * fu**a * (1 - fu) ** (m - a) for a in range(m + 1)]
    bv = [comb(n, b) * fv**b * (1 - fv) ** (n - b) for b in range(n + 1)]
    return [sum(bu[a] * bv[b] * Fraction(float(P[a, b, c])) for a in range(m + 1) for b in range(n + 1))
            for c in range(P.shape[2])]


def best_of(fn, repeat):
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def throughput_rows(degrees, precisions, repeat=3, seed=5, progress=None, points=1_000_000):
    rng = np.random.default_rng(seed)
    rows, checks = [], []
    for d in degrees:
        # `points` grid points at degree 3, fewer as the degree grows (cost ~ degree^2)
        patches = max(2, int(round(points / GRID**2 * 16 / (d + 1) ** 2)))
        P = rng.uniform(-1, 1, (patches, d + 1, d + 1, 3)).astype(np.float32).astype(np.float64)
        scale = float(np.abs(P).max())
        ref = evaluate(P, grid=GRID, method="compensated", precision="float64", dtype=np.float64).points
        # the reference itself against Fractions on a sample of grid points
        worst = 0.0
        for i, j in rng.integers(0, GRID, (6, 2)):
            u, v = i / (GRID - 1), j / (GRID - 1)
            ex = _exact_tensor(P[0], u, v)
            worst = max(worst, max(abs(float(Fraction(float(ref[0, i, j, c])) - ex[c])) for c in range(3)) / scale)
        checks.append({"degree": d, "reference_max_rel_error_vs_fraction": worst})
        npts = patches * GRID * GRID
        combos = [(m, p) for m in METHODS for p in precisions]
        evs, errs, best = {}, {}, {c: float("inf") for c in combos}
        for method, prec in combos:
            if progress:
                progress(f"degree {d}: {method} {prec}")
            ev = evs[(method, prec)] = evaluate(P, grid=GRID, method=method, precision=prec, dtype=np.float64)
            err = float(np.abs(ev.points - ref).max()) / scale
            against = "compensated float64"
            if (method, prec) == ("compensated", "float64"):  # the reference itself: use the Fraction check
                err, against = worst, "fraction sample"
            errs[(method, prec)] = (err, against)
        # round robin over the methods, best of `repeat` each: load on a shared machine hits all alike
        for _ in range(repeat):
            for method, prec in combos:
                t = time.perf_counter()
                evaluate(P, grid=GRID, method=method, precision=prec, dtype=np.float64, out=evs[(method, prec)])
                best[(method, prec)] = min(best[(method, prec)], time.perf_counter() - t)
        for method, prec in combos:
            t = best[(method, prec)]
            err, against = errs[(method, prec)]
            rows.append({"method": method, "precision": prec, "degree": d, "patches": patches,
                         "points": npts, "seconds": t, "points_per_s": npts / t, "max_rel_error": err,
                         "error_reference": against})
    return rows, checks


def compensated_cost(degrees, precisions, rounds=7, seed=9, points=300_000):
    """Cost of compensated over plain de Casteljau, timed interleaved (dc, comp, dc, comp, ...)
    on the same patches, best of `rounds` each: a shared machine's load hits both alike."""
    rng = np.random.default_rng(seed)
    out = {}
    for prec in precisions:
        ratios = {}
        for d in degrees:
            patches = max(2, int(round(points / GRID**2 * 16 / (d + 1) ** 2)))
            P = rng.uniform(-1, 1, (patches, d + 1, d + 1, 3))
            bufs = {m: evaluate(P, grid=GRID, method=m, precision=prec, dtype=np.float64)
                    for m in ("decasteljau", "compensated")}
            best = {m: float("inf") for m in bufs}
            for _ in range(rounds):
                for m in bufs:
                    t = time.perf_counter()
                    evaluate(P, grid=GRID, method=m, precision=prec, dtype=np.float64, out=bufs[m])
                    best[m] = min(best[m], time.perf_counter() - t)
            ratios[str(d)] = best["compensated"] / best["decasteljau"]
        out[prec] = ratios
    return out


def default_bicubic_row(repeat=3, seed=7):
    """The foundation's workload (W1: 10,000 bicubic patches, 32x32, float32 out, normals) with
    the default method, and its max point error in ulps of the control-point scale."""
    rng = np.random.default_rng(seed)
    P = rng.uniform(-1, 1, (10000, 4, 4, 3)).astype(np.float32)
    ev = evaluate(P, grid=GRID, normals=True)
    t = best_of(lambda: evaluate(P, grid=GRID, normals=True, out=ev), repeat)
    ref = evaluate(P[:500], grid=GRID, method="compensated", dtype=np.float64).points
    scale = float(np.abs(P).max())
    ulp = 2.0 ** (np.floor(np.log2(scale)) - 23)
    err = float(np.abs(ev.points[:500].astype(np.float64) - ref).max())
    return {"points_per_s": P.shape[0] * GRID * GRID / t, "max_error_ulps": float(err / ulp), "method": ev.method,
            "precision": ev.precision, "with_normals": True}


def _bernstein_of_roots(roots):
    a = [Fraction(1)]
    for r in roots:
        nxt = [Fraction(0)] * (len(a) + 1)
        for k, c in enumerate(a):
            nxt[k + 1] += c
            nxt[k] -= r * c
        a = nxt
    n = len(a) - 1
    return [sum(Fraction(comb(i, k), comb(n, k)) * a[k] for k in range(i + 1)) for i in range(n + 1)]


def condition_rows(precisions, progress=None):
    families = [
        ("root7", [Fraction(1)] + [Fraction(3, 4)] * 7,
         [0.75 - 1.3**-j for j in range(2, 91)] + list(np.linspace(0, 0.5, 12))),
        ("wilkinson20", [Fraction(j, 20) for j in range(1, 21)], [(2 * j - 1) / 72 for j in range(1, 37)]),
    ]
    rows = []
    d = np.array([1.0, -2.0, 0.5])
    for name, roots, svals in families:
        bF = _bernstein_of_roots(roots)
        n = len(bF) - 1
        for prec in precisions:
            dt = np.float32 if prec == "float32" else np.float64
            b = np.array([float(x) for x in bF]).astype(dt).astype(np.float64)
            s = np.array(svals).astype(dt).astype(np.float64)
            P = np.empty((1, n + 1, 2, 3))
            P[0, :, 0] = P[0, :, 1] = b[:, None] * d
            uv = np.column_stack([s, np.full(len(s), 0.25)])
            exact = []
            for x in s:
                fx = Fraction(float(x))
                terms = [Fraction(float(bi)) * comb(n, i) * fx**i * (1 - fx) ** (n - i) for i, bi in enumerate(b)]
                exact.append((sum(terms), sum(abs(t) for t in terms)))
            for method in COND_METHODS:
                if progress:
                    progress(f"condition: {name} {method} {prec}")
                pts = evaluate(P.astype(dt), uv=uv, method=method, precision=prec, dtype=np.float64).points[0, :, 0]
                for k, (p, c) in enumerate(exact):
                    if p == 0:
                        continue
                    cond = float(c / abs(p))
                    if not 1 <= cond <= 1e35:
                        continue
                    rel = abs(Fraction(float(pts[k])) - p) / abs(p) if np.isfinite(pts[k]) else float("inf")
                    rows.append({"family": name, "degree": n, "total_degree": n + 1, "method": method,
                                 "precision": prec, "s": float(s[k]), "cond": cond, "rel_error": float(rel)})
    return rows


def chart_paths(chart_path):
    """The two files plot writes: the throughput chart and NAME_condition beside it (a name
    without a suffix is PNG: NAME.png and NAME_condition.png)."""
    root, ext = os.path.splitext(str(chart_path))
    return [root + (ext or ".png"), root + "_condition" + (ext or ".png")]


def check_chart_path(chart_path):
    """BezcoreError (no matplotlib) or ValueError (a suffix it cannot write, or no such folder)
    before any measuring: found after it, the run's minutes were lost."""
    try:
        from matplotlib.backend_bases import FigureCanvasBase
    except ImportError:
        raise BezcoreError("the charts need matplotlib: pip install 'bezcore[plot]'") from None
    if str(chart_path) == "-":  # (elsewhere in the command line standard output: two charts cannot go there)
        raise ValueError("bench accuracy writes two charts, NAME.png and NAME_condition.png: -o needs a file name, "
                         "not - (standard output)")
    ext = os.path.splitext(str(chart_path))[1].lower().lstrip(".")
    kinds = FigureCanvasBase.get_supported_filetypes()
    if ext and ext not in kinds:
        raise ValueError(f"cannot write a chart as {str(chart_path)!r}: matplotlib writes {', '.join(sorted(kinds))}")
    for path in chart_paths(chart_path):
        folder = os.path.dirname(os.path.abspath(path))
        if not os.path.isdir(folder):
            raise ValueError(f"cannot write {path!r}: no folder {folder!r}")


def plot(results, chart_path):
    try:
        import matplotlib
    except ImportError:
        raise BezcoreError("the charts need matplotlib: pip install 'bezcore[plot]'") from None

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    chart_path, cond_path = chart_paths(chart_path)
    fig, ax = plt.subplots(figsize=(8, 5.5))
    tiny = {"float32": 1e-9, "float64": 1e-18}
    for r in results["throughput"]:
        err = max(r["max_rel_error"], tiny[r["precision"]])
        ax.scatter(err, r["points_per_s"], marker=MARKERS[r["method"]], color=COLORS[r["method"]],
                   s=30 + 4 * r["degree"], facecolors="none" if r["precision"] == "float32" else COLORS[r["method"]])
        ax.annotate(str(r["degree"]), (err, r["points_per_s"]), fontsize=6, xytext=(3, 3), textcoords="offset points")
    for m in METHODS:
        ax.scatter([], [], marker=MARKERS[m], color=COLORS[m], label=m)
    ax.scatter([], [], marker="o", facecolors="none", edgecolors="k", label="float32 (hollow)")
    ax.scatter([], [], marker="o", color="k", label="float64 (filled)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("max error / max|control point|  (reference: compensated float64, checked with Fraction)")
    ax.set_ylabel("points per second")
    ax.set_title(f"Speed against accuracy: {GRID}x{GRID} grids, degree labelled, {results['machine']['threads']} threads")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    with replacing(chart_path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    paths.append(str(chart_path))

    precs = sorted({r["precision"] for r in results["condition"]})
    fig, axes = plt.subplots(1, len(precs), figsize=(6.5 * len(precs), 5), squeeze=False)
    cgrid = np.logspace(0, 35, 200)
    for ax, prec in zip(axes[0], precs):
        rows = [r for r in results["condition"] if r["precision"] == prec]
        for m in COND_METHODS:
            sel = [r for r in rows if r["method"] == m]
            if not sel:
                continue
            x = [r["cond"] for r in sel]
            y = [min(max(r["rel_error"], 1e-20), 1e3) for r in sel]
            ax.scatter(x, y, marker=MARKERS[m], color=COLORS[m], s=14, alpha=0.7, label=m)
            f = bound_factor(m, 21, UNIT[prec])  # total degree 21: the lifted Wilkinson product
            if f:
                ax.plot(cgrid, [min(f(c), 1e3) for c in cgrid], color=COLORS[m], lw=1, ls="--")
        ax.axhline(UNIT[prec], color="gray", lw=0.8, ls=":")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlim(1, 1e35)
        ax.set_ylim(1e-20, 1e3)
        ax.set_xlabel("condition number  sum|b_j|B_j(s) / |p(s)|")
        ax.set_ylabel("relative error (exact Fraction reference; capped at 1e3)")
        ax.set_title(f"{prec}: points and a-priori bounds (dashed, total degree 21)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    with replacing(cond_path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    paths.append(cond_path)
    return paths


def summarise(results):
    """The issue's targets, from the measured rows."""
    out = {}
    tp = results["throughput"]
    if "compensated_cost_interleaved" in results:
        for prec, ratios in results["compensated_cost_interleaved"].items():
            out[f"compensated_cost_vs_decasteljau_interleaved_{prec}"] = ratios
    for prec in sorted({r["precision"] for r in tp}):
        ratios = {}
        for d in sorted({r["degree"] for r in tp}):
            dc = [r for r in tp if r["method"] == "decasteljau" and r["precision"] == prec and r["degree"] == d]
            cp = [r for r in tp if r["method"] == "compensated" and r["precision"] == prec and r["degree"] == d]
            if dc and cp:
                ratios[str(d)] = dc[0]["points_per_s"] / cp[0]["points_per_s"]
        out[f"compensated_cost_vs_decasteljau_{prec}"] = ratios
    cond = [r for r in results["condition"] if r["method"] == "compensated" and r["precision"] == "float64"]
    for limit in (1e13, 1e16):
        sel = [r["rel_error"] for r in cond if r["cond"] <= limit]
        if sel:
            out[f"compensated_float64_max_rel_error_cond_le_{limit:.0e}"] = max(sel)
    if "default_bicubic" in results:
        out["default_bicubic_float32"] = results["default_bicubic"]
    return out


def run(degrees=(3, 5, 10, 20), precisions=("float32", "float64"), chart="accuracy.png", json_path=None,
        repeat=5, progress=None, default_row=True, points=1_000_000):
    if isinstance(repeat, bool) or not isinstance(repeat, numbers.Integral) or repeat < 1:
        raise ValueError(f"repeat must be an integer of at least 1, got {repeat!r}")
    if not precisions or any(p not in ("float32", "float64") for p in precisions):
        raise ValueError(f"precisions must be float32 and/or float64, got {list(precisions)!r}")
    if chart:
        check_chart_path(chart)
    if json_path is not None and str(json_path) == "-":
        raise ValueError("--json needs a file name for the measurements, not - (standard output)")
    if json_path and not os.path.isdir(os.path.dirname(os.path.abspath(json_path))):
        raise ValueError(f"cannot write {json_path!r}: no folder {os.path.dirname(os.path.abspath(json_path))!r}")
    inf = info()
    results = {
        "machine": {"platform": platform.platform(), "processor": platform.processor(), "simd": inf["simd"],
                    "threads": inf["threads"], "bezcore": inf["version"]},
        "grid": GRID,
        "reference": "compensated de Casteljau in float64 (throughput chart), checked against Fraction on samples; "
                     "exact Fraction (condition chart)",
    }
    results["throughput"], results["reference_checks"] = throughput_rows(degrees, precisions, repeat, progress=progress,
                                                                         points=points)
    results["condition"] = condition_rows(precisions, progress=progress)
    if progress:
        progress("compensated against de Casteljau, interleaved")
    results["compensated_cost_interleaved"] = compensated_cost(degrees, precisions)
    if default_row:
        if progress:
            progress("default method, bicubic W1 workload")
        results["default_bicubic"] = default_bicubic_row(repeat)
    results["targets"] = summarise(results)
    results["charts"] = chart_paths(chart) if chart else []
    if json_path:  # first: the measurements stay if a chart fails
        with replacing(json_path) as tmp, open(tmp, "w") as f:
            json.dump(results, f, indent=1)
    if chart:
        plot(results, chart)
    return results
