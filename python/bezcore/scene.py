"""Scenes: patches bucketed by (kind, degree), polyhedra and groups. Backend-free plain data."""
from __future__ import annotations

import enum
import os
from dataclasses import dataclass
from typing import Optional

import numpy as np

from . import _core
from .arguments import integer
from .errors import EvaluationError, ParseError
from .point_bounds import point_bounds
from .positive_pieces import hull_points

#: Defaults of the loader's explicit limits (see docs/LIMITS.md).
DEFAULT_MAX_DEGREE = 64
#: the highest degree the core evaluates (its kMaxEvalDegree), so the most max_degree= may be
MAX_DEGREE = int(_core.info()["max_degree"])
DEFAULT_MAX_FILE_BYTES = 1 << 30
DEFAULT_MAX_VALUES = 1 << 28


class PatchKind(enum.IntEnum):
    """BezierView's patch kind codes."""

    POLYHEDRON = 1
    TRIANGLE = 3
    TENSOR = 4  # tensor-product, equal degrees
    TENSOR_GENERAL = 5  # tensor-product, degrees (m, n)
    RATIONAL = 8  # rational tensor-product, homogeneous (x*w, y*w, z*w, w)
    PN_TRIANGLE = 9
    PN_QUAD = 10

    @property
    def triangular(self) -> bool:
        return self in (PatchKind.TRIANGLE, PatchKind.PN_TRIANGLE)


#: what a .bv group line holds (the parser's limits): colour indices 0..2^30, hints of 1 to 7 digits
MAX_GROUP_COLOR = 1 << 30
MAX_SUBDIVISION = 10 ** 7 - 1


@dataclass(frozen=True)
class Group:
    """A `group <color> <name> [#N]` declaration: colour index, name, subdivision hint (N: 2^N
    segments a side in tessellate's uniform mode, at most 2^10; None: none given). Checked when
    made, as the parser checks a file's: a hint of -1 made its patches vanish, 2.5 was read as 2."""

    name: str
    color: int = 0
    subdivision: Optional[int] = None
    line: int = 0

    def __post_init__(self):
        if not isinstance(self.name, str):
            raise TypeError(f"a group's name must be a str, got {self.name!r}")
        of = f"of group {self.name!r}"
        # (as Python ints: NumPy's are taken too)
        object.__setattr__(self, "color", integer(self.color, f"the colour index {of}", 0, MAX_GROUP_COLOR))
        if self.subdivision is not None:
            object.__setattr__(self, "subdivision",
                               integer(self.subdivision, f"the subdivision hint {of}", 0, MAX_SUBDIVISION))
        object.__setattr__(self, "line", integer(self.line, f"the line {of}", 0, 2 ** 63 - 1))


#: Rational patches whose largest |weight| lies outside [2^-WEIGHT_RANGE, 2^WEIGHT_RANGE] are
#: rescaled for their float32 copy (see weights_in_float32_range).
WEIGHT_RANGE = 30


def weights_in_float32_range(points: np.ndarray) -> np.ndarray:
    """Homogeneous nets (..., 4) with each patch scaled by a power of two that brings its largest
    |weight| into [1/2, 1), for patches whose largest |weight| is outside 2^+-WEIGHT_RANGE: the
    same surface (homogeneous coordinates times a constant), and a float32 copy that neither
    underflows (weights 1e-100 read as 0: "the weight vanishes") nor overflows (1e300: "non-finite").
    Other patches keep their values, so their float32 copies and images do not change."""
    if points.shape[0] == 0:  # an empty bucket (reshape cannot infer its middle axis)
        return points
    flat = points.reshape(points.shape[0], -1, 4)
    top = np.abs(flat[..., 3]).max(axis=1) if flat.shape[1] else np.zeros(len(flat))
    off = (top > 0) & np.isfinite(top) & ((top > 2.0 ** WEIGHT_RANGE) | (top < 2.0 ** -WEIGHT_RANGE))
    if not off.any():
        return points
    exponent = np.where(off, -np.frexp(np.where(off, top, 1.0))[1], 0)
    # 2^-e overflows for a largest weight under 2^-1022 (subnormal, e.g. 1e-310): such patches
    # take it in two exact halves; the others in one step, as before (the same bits)
    wide = exponent > 1000
    half = np.where(wide, exponent // 2, 0)
    scaled = flat * np.ldexp(1.0, exponent - half)[:, None, None]
    if wide.any():
        scaled[wide] *= np.ldexp(1.0, half[wide])[:, None, None]
    return scaled.reshape(points.shape)


class PatchBucket:
    """All patches of one (kind, degree), as arrays.

    ``points`` is float64: tensor kinds ``(P, m+1, n+1, 3|4)`` (row index with u), triangular
    kinds ``(P, (d+1)(d+2)/2, 3)`` in BezierView order (4 coordinates: rational, homogeneous,
    which ``Scene.from_patches`` makes for triangles and no ``.bv`` kind holds). ``normals``
    holds the PN kinds' normal patches. ``patch_index`` is each patch's ordinal in the file, ``group`` its index into
    ``Scene.groups`` (-1: none). ``points32`` is a float32 copy made once, on first use.
    """

    def __init__(self, kind, degree, points, normal_degree=None, normals=None, patch_index=None, group=None):
        self.kind = PatchKind(kind)
        self.degree = degree
        self.normal_degree = normal_degree
        self.points = points
        self.normals = normals
        count = points.shape[0]
        self.patch_index = np.arange(count, dtype=np.int32) if patch_index is None else patch_index
        self.group = np.full(count, -1, dtype=np.int32) if group is None else group
        self._points32 = None
        self._points_scaled = None
        self._normals32 = None

    @property
    def count(self) -> int:
        return int(self.points.shape[0])

    def __len__(self) -> int:
        return self.count

    @property
    def triangular(self) -> bool:
        return self.kind.triangular

    @property
    def rational(self) -> bool:
        return self.points.shape[-1] == 4

    @property
    def points_scaled(self) -> np.ndarray:
        """``points`` with each rational patch whose largest |weight| is outside 2^+-30 scaled by
        a power of two (weights_in_float32_range): the same surface, and the same evaluation to
        the bit, but where that weight is subnormal (its patch's sums lost bits: 1e-4 of the
        vertices' size at weights 2^-1060) or its products overflow. What tessellation
        evaluates (made once, on first use, as ``points32``); ``points`` keeps the file's values."""
        if self._points_scaled is None:
            self._points_scaled = weights_in_float32_range(self.points) if self.rational else self.points
        return self._points_scaled

    @property
    def points32(self) -> np.ndarray:
        if self._points32 is None:
            self._points32 = self._as_float32(self.points_scaled, "control point")
        return self._points32

    @property
    def normals32(self):
        if self.normals is None:
            return None
        if self._normals32 is None:
            self._normals32 = self._as_float32(self.normals, "normal control point")
        return self._normals32

    def _as_float32(self, values, what):
        """The float32 copy that tessellation and rendering use; a finite float64 value beyond
        float32's range (about 3.4e38) is refused by patch, not turned into an infinity."""
        with np.errstate(over="ignore"):
            out = np.ascontiguousarray(values, dtype=np.float32)
        finite = np.isfinite(out).all(axis=tuple(range(1, out.ndim)))  # per patch (none in an empty bucket)
        if not finite.all():
            i = int(np.argmin(finite))
            big = float(np.abs(np.asarray(values[i], np.float64)).max())
            raise EvaluationError(f"patch {int(self.patch_index[i])}: a {what} coordinate of {big:.3g} is beyond "
                                  "float32's range (3.4e38), which rendering and tessellation use (all but a uniform "
                                  "float64 mesh: tessellate(scene, level=N, dtype=np.float64)); scale the scene "
                                  "down, or evaluate it in float64 (evaluate(..., dtype=np.float64))")
        return out

    def control_points(self, dtype=np.float64) -> np.ndarray:
        """The control points in float64 (no copy) or float32 (cached copy)."""
        return self.points32 if np.dtype(dtype) == np.float32 else self.points

    def __repr__(self):
        return f"PatchBucket(kind={self.kind.name}, degree={self.degree}, count={self.count})"


class Polyhedron:
    """A polygon mesh (kind 1): vertices (V, 3) and faces as offsets into an index array."""

    def __init__(self, vertices, face_offsets, face_indices, patch_index=0, group=-1):
        self.vertices = vertices
        self.face_offsets = face_offsets
        self.face_indices = face_indices
        self.patch_index = int(patch_index)
        self.group = int(group)

    @property
    def face_count(self) -> int:
        return len(self.face_offsets) - 1

    @property
    def faces(self):
        """The faces as a list of index arrays."""
        o = self.face_offsets
        return [self.face_indices[o[i]:o[i + 1]] for i in range(self.face_count)]

    def __repr__(self):
        return f"Polyhedron(vertices={len(self.vertices)}, faces={self.face_count})"


class Scene:
    """A loaded (or built) scene: ``buckets`` of patches, ``polyhedra``, ``groups``."""

    def __init__(self, buckets=(), polyhedra=(), groups=(), source="", patch_count=None):
        self.buckets = list(buckets)
        self.polyhedra = list(polyhedra)
        self.groups = list(groups)
        self.source = source
        if patch_count is None:
            patch_count = sum(b.count for b in self.buckets) + len(self.polyhedra)
        self._patch_count = int(patch_count)

    def __len__(self) -> int:
        return self._patch_count

    def __repr__(self):
        kinds = ", ".join(f"{b.count}x{b.kind.name}{b.degree}" for b in self.buckets)
        return f"Scene({len(self)} patches: {kinds}; {len(self.polyhedra)} polyhedra; {len(self.groups)} groups)"

    @classmethod
    def _from_core(cls, d):
        groups = [Group(g["name"], g["color"], g["subdivision"], g["line"]) for g in d["groups"]]
        buckets = [
            PatchBucket(b["kind"], b["degree"], b["points"], b["normal_degree"], b["normals"], b["patch_index"], b["group"])
            for b in d["buckets"]
        ]
        polys = [
            Polyhedron(p["vertices"], p["face_offsets"], p["face_indices"], p["patch_index"], p["group"])
            for p in d["polyhedra"]
        ]
        return cls(buckets, polys, groups, d["source"], d["patch_count"])

    @classmethod
    def from_patches(cls, *arrays, groups=None):
        """Builds a scene from control-point arrays.

        Each array is one bucket: ``(P, m+1, n+1, 3)`` tensor-product, ``(P, m+1, n+1, 4)``
        rational, ``(P, (d+1)(d+2)/2, 3)`` triangular or ``(P, (d+1)(d+2)/2, 4)`` rational
        triangular (homogeneous ``(x w, y w, z w, w)``, as rational tensor nets; its weights
        must keep one sign; no ``.bv`` kind holds it, so :meth:`save` refuses it). ``groups``
        optionally names a group (a name or a :class:`Group`; None: none) per array.
        """
        if groups is not None and len(groups) != len(arrays):
            raise ValueError("groups must name one group per array")
        buckets, group_list, offset = [], [], 0
        for k, a in enumerate(arrays):
            given = np.asarray(a).dtype
            if given.kind == "c":
                raise TypeError(f"array {k} must be real, got dtype {given}")
            if given.kind not in "iuf" and given != object:  # (bools, strings, dates: not coordinates)
                raise TypeError(f"array {k} must be real numbers, got dtype {given}")
            a = np.array(a, dtype=np.float64, order="C")
            if not np.all(np.isfinite(a)):
                raise ValueError(f"array {k} holds NaN or infinite control points")
            if a.ndim == 4 and a.shape[-1] in (3, 4):
                m, n = a.shape[1] - 1, a.shape[2] - 1
                if m < 1 or n < 1:
                    raise ValueError(f"array {k}: degrees must be at least 1")
                kind = PatchKind.RATIONAL if a.shape[-1] == 4 else (PatchKind.TENSOR if m == n else PatchKind.TENSOR_GENERAL)
                degree = (m, n)
            elif a.ndim == 3 and a.shape[-1] in (3, 4):
                try:
                    degree = triangle_degree(a.shape[1])
                except ValueError as e:
                    raise ValueError(f"array {k} of shape {a.shape} is read as triangular patches: {e} "
                                     "(one tensor-product patch of shape (m+1, n+1, 3) is passed as P[None])") from None
                kind = PatchKind.TRIANGLE
                if a.shape[-1] == 4:  # the evaluator's rule for rational triangles, said here
                    w = a[..., 3]
                    mixed = ~(np.all(w > 0, axis=1) | np.all(w < 0, axis=1))
                    if mixed.any():
                        p = int(np.argmax(mixed))
                        raise ValueError(f"array {k}, patch {p}: a rational triangle needs weights of one sign "
                                         f"(nonzero), got {w[p].min():g} to {w[p].max():g}")
            else:
                raise ValueError(f"array {k} has shape {a.shape}: expected (P, m+1, n+1, 3|4) or (P, (d+1)(d+2)/2, 3|4)")
            if max(np.atleast_1d(degree)) > DEFAULT_MAX_DEGREE:
                raise ValueError(f"array {k}: degree {degree} is over the limit of {DEFAULT_MAX_DEGREE} (docs/LIMITS.md)")
            gid = -1
            if groups is not None:
                g = groups[k]
                if g is not None:  # (None: the array's patches in no group)
                    if not isinstance(g, (Group, str)):
                        raise TypeError(f"groups[{k}] must be a name, a Group or None, got {g!r}")
                    group_list.append(g if isinstance(g, Group) else Group(g))
                    gid = len(group_list) - 1
            count = a.shape[0]
            buckets.append(PatchBucket(kind, degree, a, patch_index=np.arange(offset, offset + count, dtype=np.int32),
                                       group=np.full(count, gid, dtype=np.int32)))
            offset += count
        return cls(buckets, (), group_list, "<arrays>")

    def save(self, path):
        """Writes the scene as BezierView ``.bv`` (:mod:`bezcore.bv_writer`): it loads back
        with the same patches (kinds, degrees, ``patch_index``; buckets of one kind and degree
        merged, empty ones dropped), control points and weights (bit for bit), PN normal
        patches, polyhedra and groups (see bv_writer for when a group is declared twice).
        Returns the path; OSError when it cannot be written; ValueError, and no file, for what
        .bv cannot hold (rational triangular patches, among others)."""
        from .bv_writer import save_bv

        return save_bv(self, path)

    def has_points(self) -> bool:
        """Whether a patch or a polyhedron vertex is there: a scene of empty buckets, or of a
        polyhedron with no vertices (a .bv may hold one), has none, and no bounds."""
        return any(b.count for b in self.buckets) or any(len(p.vertices) for p in self.polyhedra)

    def bounds(self):
        """Axis-aligned bounds (lo, hi) of the control points (projected for rational
        patches) and polyhedron vertices: the surface lies inside them. A rational tensor
        patch with weights of both signs or zero (which the evaluator takes while its weight
        function keeps one sign) counts the control points of pieces with positive weights instead
        (positive_pieces.py), since its surface can leave the box of its own; EvaluationError
        when its weight vanishes or changes sign on the domain."""
        pts = []
        for b in self.buckets:
            if b.count == 0:  # (an empty bucket has no points; its reshape to patches cannot infer an axis)
                continue
            p = b.points.reshape(-1, b.points.shape[-1])
            if b.rational:
                w = p[:, 3:4]
                p = p[:, :3] / np.where(w == 0, 1, w)
                if not b.triangular:
                    flat = b.points.reshape(len(b), -1, 4)
                    mixed = ~(np.all(flat[..., 3] > 0, axis=1) | np.all(flat[..., 3] < 0, axis=1))
                    if mixed.any():
                        keep = np.repeat(~mixed, flat.shape[1])
                        p = np.concatenate([p[keep]] + [hull_points(b.points[k], int(b.patch_index[k]))
                                                        for k in np.nonzero(mixed)[0]])
            pts.append(p[:, :3])
        pts += [p.vertices for p in self.polyhedra if len(p.vertices)]
        if not pts:
            raise ValueError("an empty scene has no bounds")
        return point_bounds(pts)

    def evaluate(self, grid, *, derivatives=0, normals=False, dtype=np.float32, backend="cpu", threads=None,
                 method="auto", precision=None, tol=None, curvature=False):
        """Evaluates every patch bucket on a grid; returns one Evaluation per bucket, in the
        order of ``self.buckets`` (PN kinds take their normals from the normal patch).
        ``curvature=True`` adds the curvature arrays (see :class:`~bezcore.Evaluation`); then every
        array comes from the float64 control points, rounded once to ``dtype``."""
        from .evaluation import evaluate, evaluate_triangles

        results = []
        for b in self.buckets:
            ctrl = b.points if curvature else b.control_points(dtype)
            ncp = None if not normals else b.normals32 if np.dtype(dtype) == np.float32 else b.normals
            fn = evaluate_triangles if b.triangular else evaluate
            results.append(fn(ctrl, grid=grid, derivatives=derivatives, normals=normals, dtype=dtype,
                              backend=backend, threads=threads, normal_patches=ncp, method=method,
                              precision=precision, tol=tol, curvature=curvature))
        return results


def triangle_degree(count: int) -> int:
    """Degree d of a triangular patch with `count` = (d+1)(d+2)/2 control points."""
    d = int(round((np.sqrt(8 * count + 1) - 3) / 2))
    if d < 1 or (d + 1) * (d + 2) // 2 != count:
        raise ValueError(f"{count} control points do not form a triangular patch ((d+1)(d+2)/2 for d >= 1)")
    return d


def load(path, format=None, *, max_degree=DEFAULT_MAX_DEGREE, max_file_bytes=DEFAULT_MAX_FILE_BYTES,
         max_values=DEFAULT_MAX_VALUES) -> Scene:
    """Loads a .bv, .obj or .off scene (by extension; ``format=`` overrides) from a file or a
    pipe (``/dev/stdin``, a shell's ``<(...)``, a named FIFO whose writer is there: docs/LIMITS.md).

    Raises :class:`bezcore.ParseError` with path, line and column on bad input; never returns
    a partial scene.
    """
    path = os.fsencode(path)  # bytes: a file name that is not UTF-8 is opened as the file system has it
    if format is not None and not isinstance(format, str):
        raise TypeError(f"format must be 'bv', 'obj', 'off' or None, got {format!r}")
    return Scene._from_core(_core.load(path, format or "", *_limits(max_degree, max_file_bytes, max_values)))


def loads(text: str, format="bv", *, path="<string>", max_degree=DEFAULT_MAX_DEGREE,
          max_file_bytes=DEFAULT_MAX_FILE_BYTES, max_values=DEFAULT_MAX_VALUES) -> Scene:
    """Parses scene text, a str or bytes (as a file holds them: Latin-1 group names too), as
    :func:`load` parses a file."""
    if isinstance(text, (bytearray, memoryview)):
        text = bytes(text)
    if not isinstance(text, (str, bytes)):  # (the core's own refusal repeated the whole argument list)
        raise TypeError(f"loads takes the scene as a str or bytes, got {type(text).__name__} (bezcore.load reads "
                        "files)")
    for name, value in (("format", format), ("path", path)):
        if not isinstance(value, str):
            raise TypeError(f"{name} must be a str, got {value!r}")
    return Scene._from_core(_core.parse_text(text, format, path, *_limits(max_degree, max_file_bytes, max_values)))


def _limits(max_degree, max_file_bytes, max_values):
    """The loaders' limits, checked (a float or None failed in the core with the whole text in
    its message, and True was taken as 1)."""
    return (integer(max_degree, "max_degree", 1, MAX_DEGREE),
            integer(max_file_bytes, "max_file_bytes", 0, 2 ** 63 - 1),
            integer(max_values, "max_values", 0, 2 ** 63 - 1))


__all__ = ["PatchKind", "Group", "PatchBucket", "Polyhedron", "Scene", "load", "loads", "ParseError", "triangle_degree"]
