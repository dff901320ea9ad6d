"""Evaluation at any floating-point scale: patches whose coordinates are far from 1 are evaluated
scaled by a power of two, and the results scaled back.

Normals and curvature multiply coordinates together (|S_u x S_v|^2 is the fourth power of the
size, curvature's terms the sixth), so in float64 normals came out zero beyond about 1e77 and
wrong below 1e-100, and curvature read 0 without its degenerate flag near 1e150. A power of two
commutes with every rounding step as long as nothing overflows or underflows, so a patch scaled
into range and back gives the bits an unbounded exponent would: the same normals, points and
derivatives times 2^e, curvature times 2^-e (Gaussian 2^-2e). Patches whose coordinates lie
within 2^+-RANGE are left alone, so their results do not change by a bit.

Two limits of one power of two per patch: a coordinate more than about 2^1000 below the patch's
largest one underflows to 0 once the patch is scaled down (a patch 2^100 wide with z = 1e-300);
and float32 outputs in float32's subnormal range (below about 1.2e-38) are rounded twice, so
they can be one unit (2^-149) off."""
from __future__ import annotations

import numpy as np

#: Coordinates up to 2^RANGE in magnitude (and down to 2^-RANGE) are evaluated as given: the
#: sixth power of 2^64 is still far inside float64's range (2^1023).
RANGE = 64
#: ... and in float32 working precision (methods with precision="float32") up to 2^RANGE32:
#: |S_u x S_v|^2, the fourth power, overflowed float32 from about 1e10 (a zero normal) and
#: underflowed below about 1e-12 (the control net's fallback normal, wrong).
RANGE32 = 16


def scale_into_range(ctrl, bits=RANGE):
    """ctrl (P, ..., 3|4) -> (the same array or a scaled copy, exponents (P,) int or None). Each
    patch whose largest |coordinate| lies outside 2^+-bits (RANGE, or RANGE32 for float32
    working precision) gets its coordinates multiplied by
    2^-e (e the exponent of that largest one); a rational patch (x w, y w, z w, w) first has
    all four columns brought to a largest |weight| in [1/2, 1) (the same surface), and e is then
    taken from its x w, y w, z w. Other patches keep their values; None when none is off."""
    if ctrl.size == 0:
        return ctrl, None
    P = ctrl.shape[0]
    HI, LO = 2.0**bits, 2.0**-bits
    rational = ctrl.shape[-1] == 4
    # The common case first, in one pass: every patch's largest |value| (weights included) in
    # range, and for a rational net its largest |weight| and |x w, y w, z w| in range too.
    peak = np.abs(ctrl.reshape(P, -1)).max(axis=1)
    if peak.max() <= HI and peak.min() >= LO and not rational:
        return ctrl, None
    flat = ctrl.reshape(P, -1, ctrl.shape[-1])
    if rational and np.all(_in_range(np.abs(flat[..., 3]).max(axis=1), bits)) and \
            np.all(_in_range(np.abs(flat[..., :3]).max(axis=(1, 2)), bits)):
        return ctrl, None
    if not rational and np.all(_in_range(peak, bits)):
        return ctrl, None
    weight_exp = np.zeros(len(flat), np.int64)
    if rational:
        top_w = np.abs(flat[..., 3]).max(axis=1)
        off_w = ~_in_range(top_w, bits)
        weight_exp = np.where(off_w, np.frexp(np.where(off_w, top_w, 1.0))[1], 0)
    top = np.ldexp(np.abs(flat[..., :3]).max(axis=(1, 2)).astype(np.float64), -weight_exp)
    off = ~_in_range(top, bits)
    if not off.any() and not weight_exp.any():
        return ctrl, None
    exponent = np.where(off, np.frexp(np.where(off, top, 1.0))[1], 0)
    scaled = np.array(flat, copy=True)
    scaled = np.ldexp(scaled, -weight_exp[:, None, None].astype(np.int32)).astype(ctrl.dtype)
    scaled[..., :3] = np.ldexp(scaled[..., :3], -exponent[:, None, None].astype(np.int32))
    return np.ascontiguousarray(scaled.reshape(ctrl.shape)), (exponent if off.any() else None)


def _in_range(top, bits=RANGE):
    """Zero, non-finite (refused later, by the evaluator) or within 2^+-bits: left alone."""
    return (top == 0) | ~np.isfinite(top) | ((top <= 2.0**bits) & (top >= 2.0**-bits))


#: How each output scales with the coordinates: points and derivatives as they do, normals and
#: the degenerate flag not at all, curvature inversely (Gaussian curvature as the square).
POWER = {"points": 1, "du": 1, "dv": 1, "duu": 1, "duv": 1, "dvv": 1, "mean": -1, "k1": -1, "k2": -1, "gaussian": -2}


def restore_scale(outputs, exponent):
    """Scales the arrays of `outputs` (name -> (P, ...) array, changed in place) back by
    2^(POWER[name] * exponent) per patch."""
    for name, array in outputs.items():
        power = POWER.get(name, 0)
        if power == 0:
            continue
        e = (power * exponent).reshape((-1,) + (1,) * (array.ndim - 1)).astype(np.int32)
        with np.errstate(over="ignore"):
            array[...] = np.ldexp(array, e)  # a value past the output's range is an infinity, as its true size
