"""Triangle meshes from scenes (uniform tessellation) and their export."""
from __future__ import annotations

import os
import time

import numpy as np

from . import _core
from .arguments import MAX_SEGMENTS, integer, switch, thread_count
from .atomic_write import replacing
from .stream_write import copy_all
from .memory import check_fits
from .scene import Scene, triangle_degree

#: Segments per patch side when neither ``level`` nor a group's ``#N`` hint says otherwise.
DEFAULT_LEVEL = 16


def int32_indices(values, name: str) -> np.ndarray:
    """An index array (triangles, patch ids) as contiguous int32, refused when a value does not
    fit: a plain cast wraps 2^32 + 1 to 1, which would draw or save the wrong triangle silently."""
    a = np.asarray(values)
    if a.size and a.dtype.kind not in "iu":
        raise TypeError(f"{name} must be integers, got dtype {a.dtype}")
    if a.size and (int(a.min()) < -(2**31) or int(a.max()) > 2**31 - 1):
        raise ValueError(f"{name} holds values beyond the int32 range (2^31 - 1): "
                         f"{int(a.min())} to {int(a.max())}")
    return np.ascontiguousarray(a, np.int32)


def _triangle_rows(triangles, nvertices):
    """`triangles` as (T, 3) int32 whose every index names one of `nvertices` vertices, or
    ValueError naming the first that does not."""
    t = int32_indices(triangles, "triangles")
    if t.ndim != 2 or t.shape[1] != 3:
        raise ValueError(f"triangles must be (T, 3), got shape {t.shape}")
    bad = np.nonzero(np.any((t < 0) | (t >= nvertices), axis=1))[0]
    if len(bad):
        raise ValueError(f"triangle {int(bad[0])} is {t[bad[0]].tolist()}: its vertex indices must lie from 0 "
                         f"to {nvertices - 1} (the mesh has {nvertices} vertices)")
    return t


def _finite_rows(values, width, name, count=None, dtype=np.float32):
    """values as C-contiguous `dtype` (float32, or float64) for a file: shape (count, width) (or
    (count,) when width is None), every entry finite after the cast. A NaN or an infinity (a
    float64 beyond float32's range becomes one) is refused with its row, not written where
    readers would choke on it."""
    a = np.asarray(values)
    if a.dtype.kind not in "biuf":
        raise TypeError(f"{name} must be real numbers, got dtype {a.dtype}")
    shape = "(V,)" if width is None else f"(V, {width})"
    if (a.ndim != 1) if width is None else (a.ndim != 2 or a.shape[1] != width):
        raise ValueError(f"{name} must be {shape}, got shape {a.shape}")
    if count is not None and len(a) != count:
        raise ValueError(f"{name} has {len(a)} rows for {count} vertices")
    with np.errstate(over="ignore", invalid="ignore"):
        out = np.ascontiguousarray(a, dtype)
    bad = ~np.isfinite(out).all(axis=tuple(range(1, out.ndim)))  # per row (an empty mesh has none)
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"{name} row {i} is {a[i].tolist()!r}: not finite in {np.dtype(dtype).name}, so not written")
    return out


class Mesh:
    """Triangles with per-vertex normals: ``vertices`` (V, 3) float32 (or float64, as
    ``tessellate(..., dtype=)`` asked), ``normals`` (V, 3) (or
    None: rendered flat, each triangle with its geometric normal, as polyhedra are),
    ``triangles`` (T, 3) int32 (counter-clockwise about the normal: lit two-sided, a triangle
    wound the other way about its vertex normals is drawn as if it were not; one-sided, the
    winding decides which triangles are culled), ``patch_ids`` (T,) the
    file ordinal of each triangle's patch, ``uv`` (V, 2) float32 the patch parameters of each
    vertex (or None), and ``stats``. Vertices are per patch; shared patch edges carry
    bit-identical positions, so :meth:`weld` joins them exactly.

    ``uv`` from :func:`tessellate`: tensor patches (u_i, v_j) = (i/(N-1), j/(N-1)) at grid
    vertex i*N + j (the order of :func:`grid_triangles` and of ``evaluate(grid=N)``);
    triangular patches the barycentric (v, w) = (s, t) (u = 1 - s - t), vertex (a, b) of
    :func:`triangle_grid_triangles` having (s, t) = (b/(N-1), a/(N-1)), the order of
    ``evaluate_triangles(grid=N)``; polyhedra (0, 0), since their faces have no parameters.

    ``curvature``: None, or per-vertex curvature as a dict: "gaussian", "mean", "k1", "k2"
    (V,) float32 and "degenerate" (V,) bool (see ``bezcore.mesh_curvature``)."""

    #: The keys of ``Mesh.curvature``.
    CURVATURE_KEYS = ("gaussian", "mean", "k1", "k2", "degenerate")

    def __init__(self, vertices, normals, triangles, patch_ids, stats=None, uv=None, curvature=None):
        self.vertices = vertices
        self.normals = normals
        self.triangles = triangles
        self.patch_ids = patch_ids
        self.uv = uv
        self.curvature = curvature
        self.stats = dict(stats or {})

    def __repr__(self):
        return f"Mesh({len(self.vertices)} vertices, {len(self.triangles)} triangles)"

    def save(self, path, curvature=False, format=None):
        """Writes .obj (text; ``vt`` lines from ``uv``) or .ply (binary, with normals, the vertex
        properties ``u``, ``v`` and the face property ``patch_id``). ``curvature=True`` adds
        ``mesh.curvature`` as the PLY vertex properties float ``gaussian``, ``mean``, ``k1``,
        ``k2`` and uchar ``degenerate``; .ply only (OBJ has no per-vertex scalars). Vertices
        and normals are written in the vertices' precision: float32 (and float16: OBJ with 9
        digits, PLY ``float``), float64 (and any other type, integers too: 17 digits,
        ``double``), either read back bit for bit; uv and
        curvature (float32 in every mesh) as float32; ``patch_id`` -1 where ``patch_ids`` is None.
        The file appears whole or not at all (written beside it, then moved over it): one that
        cannot be written raises OSError (FileNotFoundError, ...) naming it, and leaves what
        was there before. ValueError for arrays of the wrong shape, naming the bad row.
        ``path`` may be a binary file object (``io.BytesIO``, a file opened "wb"): then
        ``format=`` ("obj" or "ply") says which, as it does for a name without the suffix."""
        import io

        if isinstance(path, io.TextIOBase):
            raise TypeError("Mesh.save writes bytes: open the file in binary mode ('wb'), or use io.BytesIO")
        stream = path if hasattr(path, "write") else None
        name = "a file object" if stream is not None else repr(os.fsdecode(os.fspath(path)))
        if format is not None and format not in ("obj", "ply"):
            raise ValueError(f"cannot save {name}: format must be 'obj' or 'ply', got {format!r}")
        if format is None:
            suffix = "" if stream is not None else os.path.splitext(os.fsdecode(os.fspath(path)))[1].lower()
            if suffix not in (".obj", ".ply"):
                raise ValueError(f"cannot save {name}: expected a .obj or .ply file name"
                                 + (" (or format='obj' or 'ply')" if stream is None else ": give format='obj' or 'ply'"))
            format = suffix[1:]
        obj = format == "obj"
        path = name if stream is not None else os.fsdecode(os.fspath(path))
        curv = None
        if curvature:
            if obj:
                raise ValueError(f"cannot save curvature to {name}: OBJ has no per-vertex scalars; use .ply")
            if self.curvature is None:
                raise ValueError("this mesh has no curvature: set mesh.curvature = bezcore.mesh_curvature(scene, mesh)")
            curv = self._curvature_arrays()
        # (a float64 mesh keeps its precision in the file: vertices and normals as doubles)
        # (float16 and float32 as float32; anything else, integers and long doubles too, as doubles:
        # float32 wrote the integer 16777217 as 16777216)
        kind = np.asarray(self.vertices).dtype
        precision = np.float32 if kind in (np.float16, np.float32) else np.float64
        vertices = _finite_rows(self.vertices, 3, "vertices", dtype=precision)
        n = len(vertices)
        normals = None if self.normals is None else _finite_rows(self.normals, 3, "normals", n, dtype=precision)
        uv = None if self.uv is None else _finite_rows(self.uv, 2, "uv", n)
        triangles = _triangle_rows(self.triangles, n)  # (T, 3): other rows would be read as triples
        patch_ids = None if obj else self._patch_id_rows(len(triangles))
        if stream is not None:  # (the core writes files: one beside nothing, then its bytes)
            import tempfile

            with tempfile.TemporaryDirectory() as folder:
                tmp = os.path.join(folder, "mesh." + format)
                _core.save_mesh(os.fsencode(tmp), vertices, normals, triangles, patch_ids, uv, curv)
                with open(tmp, "rb") as f:
                    copy_all(f, stream)
            return
        with replacing(path, suffix="." + format) as tmp:  # whole or not at all: a failed save keeps the file
            _core.save_mesh(os.fsencode(tmp), vertices, normals, triangles, patch_ids, uv, curv)

    def _patch_id_rows(self, count):
        """patch_ids as (T,) int32 for PLY's face property; -1 (no patch) where the mesh has none."""
        if self.patch_ids is None:
            return np.full(count, -1, np.int32)
        ids = int32_indices(self.patch_ids, "patch_ids")
        if ids.shape != (count,):
            raise ValueError(f"patch_ids must be (T,) = ({count},), one per triangle, got shape {ids.shape}")
        return ids

    def _curvature_arrays(self):
        missing = [k for k in self.CURVATURE_KEYS if k not in self.curvature]
        if missing:
            raise ValueError(f"mesh.curvature lacks {', '.join(missing)}")
        out = {}
        for k in self.CURVATURE_KEYS:
            a = np.asarray(self.curvature[k]).reshape(-1)
            if len(a) != len(self.vertices):
                raise ValueError(f"mesh.curvature[{k!r}] has {len(a)} values for {len(self.vertices)} vertices")
            if k == "degenerate":
                if not np.all((a == 0) | (a == 1)):
                    raise ValueError("mesh.curvature['degenerate'] must hold only True/False (0/1); "
                                     f"it holds {a[(a != 0) & (a != 1)][0].item()!r}")
                out[k] = np.ascontiguousarray(a, np.uint8)
            else:
                out[k] = _finite_rows(a, None, f"mesh.curvature[{k!r}]")
        return out

    def flipped(self):
        """The mesh with every patch's orientation reversed: normals negated, triangle winding
        reversed (principal curvatures swap and change sign; mean curvature changes sign)."""
        curv = None
        if self.curvature is not None:
            c = self.curvature
            curv = dict(c)
            if "mean" in c:
                curv["mean"] = -np.asarray(c["mean"])
            if "k1" in c and "k2" in c:
                curv["k1"], curv["k2"] = -np.asarray(c["k2"]), -np.asarray(c["k1"])
        return Mesh(self.vertices, None if self.normals is None else -np.asarray(self.normals),
                    np.ascontiguousarray(np.asarray(self.triangles)[:, ::-1]), self.patch_ids, self.stats, uv=self.uv,
                    curvature=curv)

    def edge_uses(self):
        """The triangles' edges as (E, 2) vertex index pairs (the smaller index first, sorted)
        and how many triangles use each (E,). After ``weld()`` a closed surface uses every edge
        twice; an edge used once lies on the surface's boundary or on a crack, and one used more
        than twice joins more than two triangles (a fin or a repeated triangle)."""
        t = _triangle_rows(self.triangles, len(self.vertices))
        edges = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
        if len(edges) == 0:
            return np.zeros((0, 2), np.int32), np.zeros(0, np.int64)
        unique, counts = np.unique(edges, axis=0, return_counts=True)
        return unique.astype(np.int32, copy=False), counts

    #: Welded vertices whose normals were further apart than this (degrees) count as a crease.
    CREASE_DEGREES = 1.0

    def weld(self, *, keep_degenerate=False):
        """A copy whose vertices with bit-identical positions are merged, -0 and +0 taken as one
        (normals, uv and curvature: the first vertex's, so on a shared patch edge the uv is the
        first patch's, and where patches meet at a crease the normal is one patch's). A
        triangle whose corners then repeat a vertex (about a side collapsed to a point, as at the
        teapot's lid and bottom: it has no area) is dropped, with its patch id, unless
        ``keep_degenerate``: so after welding a closed surface uses every edge twice
        (``edge_uses``). Vertices that only dropped triangles used are kept. ``stats`` are
        this mesh's with "vertices" and "triangles" counted again, and "weld": the counts
        before, "dropped_triangles", "kept_triangles" (the indices of the triangles kept, for
        data of one's own per triangle; None where none was dropped) and "creases" (merged
        positions whose normals were more than CREASE_DEGREES apart)."""
        v = np.ascontiguousarray(self.vertices)
        if v.ndim != 2 or v.shape[1] != 3:
            raise ValueError(f"vertices must be (V, 3), got shape {v.shape}")
        faces = _triangle_rows(self.triangles, len(v))
        for name, rows, width in (("normals", self.normals, 3), ("uv", self.uv, 2)):
            if rows is not None and np.shape(rows) != (len(v), width):  # (its rows are taken per vertex)
                raise ValueError(f"{name} must be ({len(v)}, {width}), one row per vertex, got shape {np.shape(rows)}")
        for name, values in (self.curvature or {}).items():
            if np.shape(values) != (len(v),):
                raise ValueError(f"curvature[{name!r}] must be ({len(v)},), one value per vertex, got shape "
                                 f"{np.shape(values)}")
        patch_ids = None if self.patch_ids is None else np.asarray(self.patch_ids)
        if patch_ids is not None and len(patch_ids) != len(faces):
            raise ValueError(f"patch_ids must have one entry per triangle ({len(faces)}), got {len(patch_ids)}")
        same = v + v.dtype.type(0)  # -0 + 0 is +0: the same point (a net and its negation give either)
        key = same.view(np.dtype((np.void, 3 * v.dtype.itemsize))).ravel()  # float32 or float64 rows
        _, first, inverse = np.unique(key, return_index=True, return_inverse=True)
        inverse = inverse.reshape(-1)
        curv = None if self.curvature is None else {k: np.asarray(vals)[first] for k, vals in self.curvature.items()}
        tris = inverse.astype(np.int32)[faces]
        kept = None
        if not keep_degenerate and len(tris):
            keep = (tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2]) & (tris[:, 0] != tris[:, 2])
            if not keep.all():
                kept = np.nonzero(keep)[0]
                tris = tris[kept]
                patch_ids = None if patch_ids is None else patch_ids[kept]
        stats = dict(self.stats)
        stats.update(vertices=len(first), triangles=len(tris),
                     weld={"from_vertices": len(v), "from_triangles": len(faces),
                           "dropped_triangles": 0 if kept is None else len(faces) - len(kept),
                           "kept_triangles": kept, "creases": self._creases(first, inverse)})
        return Mesh(v[first], None if self.normals is None else np.asarray(self.normals)[first], tris,
                    patch_ids, stats, uv=None if self.uv is None else np.asarray(self.uv)[first], curvature=curv)

    def _creases(self, first, inverse):
        """How many welded positions merged vertices whose normals lie more than
        CREASE_DEGREES apart (0 without normals)."""
        if self.normals is None or len(inverse) == 0:
            return 0
        n = np.asarray(self.normals, np.float64)
        length = np.linalg.norm(n, axis=1)
        unit = np.divide(n, length[:, None], out=np.zeros_like(n), where=length[:, None] > 0)
        cos = np.sum(unit * unit[first][inverse], axis=1)
        return int(len(np.unique(inverse[cos < np.cos(np.radians(self.CREASE_DEGREES))])))


def grid_triangles(N: int) -> np.ndarray:
    """Triangles of an N x N tensor grid (index i*N + j), oriented along S_u x S_v."""
    i, j = np.meshgrid(np.arange(N - 1), np.arange(N - 1), indexing="ij")
    v00 = (i * N + j).ravel()
    v10, v01, v11 = v00 + N, v00 + 1, v00 + N + 1
    return np.stack([np.stack([v00, v10, v11], 1), np.stack([v00, v11, v01], 1)], 1).reshape(-1, 3).astype(np.int32)


def triangle_grid_triangles(N: int) -> np.ndarray:
    """Triangles of a triangular grid with N points per side in BezierView order (rows a of
    length N - a), oriented along S_s x S_t."""
    def idx(a, b):
        return a * N - a * (a - 1) // 2 + b

    tris = []
    for a in range(N - 1):
        b = np.arange(N - 1 - a)
        tris.append(np.stack([idx(a, b), idx(a, b + 1), idx(a + 1, b)], 1))
        b = np.arange(N - 2 - a)
        if len(b):
            tris.append(np.stack([idx(a, b + 1), idx(a + 1, b + 1), idx(a + 1, b)], 1))
    return np.concatenate(tris).astype(np.int32) if tris else np.zeros((0, 3), np.int32)


def grid_uv(N: int) -> np.ndarray:
    """(u, v) of the N x N tensor grid, (N*N, 2) float32, vertex i*N + j at (i/(N-1), j/(N-1))."""
    s = np.arange(N, dtype=np.float64) / (N - 1) if N > 1 else np.zeros(1)
    u, v = np.meshgrid(s, s, indexing="ij")
    return np.stack([u.ravel(), v.ravel()], 1).astype(np.float32)


def triangle_grid_uv(N: int) -> np.ndarray:
    """Barycentric (s, t) of the triangular grid, (N(N+1)/2, 2) float32 in BezierView order:
    row a, entry b at (b/(N-1), a/(N-1))."""
    a = np.concatenate([np.full(N - k, k) for k in range(N)])
    b = np.concatenate([np.arange(N - k) for k in range(N)])
    d = float(N - 1) if N > 1 else 1.0
    return np.stack([b / d, a / d], 1).astype(np.float32)


def _levels(scene: Scene, bucket, level):
    """Segments per side for each patch of a bucket: `level`, else the group hint (2^N, as
    BezierView's subdivision depth, #0 one segment; N above 10 taken as 10: 1024 segments),
    else DEFAULT_LEVEL."""
    if level is not None:
        return np.full(bucket.count, int(level))
    out = np.full(bucket.count, DEFAULT_LEVEL)
    for k, g in enumerate(bucket.group):
        if g >= 0 and scene.groups[g].subdivision is not None:
            out[k] = 2 ** min(int(scene.groups[g].subdivision), 10)
    return out


def tessellate(scene: Scene, camera=None, width=1024, height=768, *, tolerance_px=0.5, tolerance=None, level=None,
               cull=True, two_sided=True, off_view=None, max_level=None, split="auto", dtype=np.float32,
               backend="cpu", threads=None, tight_bounds=True, join_tolerance=1e-4) -> Mesh:
    """Triangles for a scene.

    Adaptive (with ``camera``, a :class:`bezcore.Camera`, viewing a ``width`` x ``height`` image):
    every patch edge gets its own level from its control points, every interior the level its
    net needs, so the mesh stays within ``tolerance_px`` pixels of the surface on screen, and
    shared edges get the same vertices on both sides (no cracks). ``cull`` drops patches whose
    control points all lie outside one frustum plane and, with ``two_sided=False``, patches
    that face away from the camera everywhere, and within tensor-product patches the triangles
    over the parts (a 4 x 4th of the patch, or sub-patch) that do, where they face away on
    screen too (the mesh is then open where the surface turns away;
    ``mesh.stats["back_faces_dropped"]``). ``off_view="coarse"`` (the default with ``cull``)
    holds only what the view can show to the tolerance: where pieces of a patch lie outside one
    frustum plane together (beside the image, or nearer than the near plane), its triangles
    there stay as coarse as the crack-free joins allow, and lie outside that plane too;
    ``"exact"`` (the default without ``cull``) holds every part of every patch kept to it, as a
    mesh for other views needs; a number U holds the parts off the view to the tolerance as if
    they were on it, or to U scene units, whichever is coarser (U where their depth was clamped
    to the near plane, as beside or behind the eye), as a shadow map needs, with ``cull=False``
    (``render`` gives U = ``tolerance_px`` shadow-map texels). ``max_level`` caps the segments per edge or
    direction (default 256; of each sub-patch with ``split``). ``split=k`` (a power of two) cuts every tensor-product patch into
    k x k sub-patches and every triangular one into the k^2 triangles of its lattice of step
    1/k, each with levels of its own, so that the levels follow the view within a patch;
    ``"auto"`` (the default) cuts them in two each way, and again, while the sub-patches
    not culled average at least 64 triangles (32 grid cells) and the triangle count falls,
    up to 64 x 64 (``mesh.stats["split"]`` says which).
    ``tight_bounds`` (default True) bounds the polynomial patches on screen, which are rational
    there, by the quotient rule's exact numerators too, as rational patches always are: fewer
    triangles (a median 6.5% fewer over the benchmark views) for about twice the time; ``render``
    keeps False (its frames measured no faster with them). Triangular patches' interiors take
    the numerator bound either way (for them it changes the sides). The uniform mode ignores it
    (``render`` refuses True with ``level=`` or a given mesh).
    Sides that two patches share with other control points (a degree-elevated copy of the
    side, or one written with fewer digits) are tessellated as one curve, the lower degree's,
    where they have the same end points and their control points, at one degree, lie within
    ``join_tolerance`` (default 1e-4, at most 1e-2; 0 for exact raisings only) times that curve's
    size (the diagonal of its control points' box) of each other: both patches then take its
    level and vertices, so no crack opens there. ``mesh.stats["sides_joined"]`` counts such
    sides; ``["join_gap"]`` is the widest distance between a side's control points and its
    curve's, in scene units, and ``["join_gap_ratio"]`` the widest over the curve's size. The
    uniform mode gives such a side the grid row (but its corners) of the side whose curve it
    takes, where both patches have one level.
    Without a camera, ``tolerance=`` (scene units) gives the same adaptive mesh for a
    world-space tolerance. ``mesh.stats`` says how many patches were culled,
    the largest level, and each patch's levels. docs/TESSELLATION.md has the bounds. The bounds
    hold for the vertices as evaluated (float64); ``dtype`` (float32, the default, or float64)
    is how they are stored, and ``mesh.stats["vertex_rounding"]`` (and ``["vertex_rounding_px"]``)
    how far that may move them: in float32 far from the origin a share of the tolerance, with a
    ``PrecisionWarning`` from 5% of it on (docs/LIMITS.md).

    Uniform (``level=N``, with or without a camera, or no camera and no tolerance): every patch side cut into N segments
    (default: each group's ``#N`` hint as 2^N segments, N up to 10, else 16); the adaptive mode's
    ``tolerance_px``, ``cull``, ``two_sided``, ``off_view``, ``max_level`` and ``split`` (but 1 or
    "auto") are refused there, as are ``width``/``height`` without a camera: they would change
    nothing. A uniform mesh past 80% of the available memory is refused before it is made.
    Polyhedra are fan-triangulated with flat normals in both modes."""
    if camera is not None and not hasattr(camera, "view_matrix"):
        raise TypeError(f"camera must be a bezcore.Camera, got {type(camera).__name__} "
                        "(for a uniform level write tessellate(scene, level=N))")
    if not isinstance(scene, Scene):
        raise TypeError(f"tessellate() takes a bezcore.Scene, got {type(scene).__name__}")
    if level is not None:
        level = integer(level, "level", 1, MAX_SEGMENTS)
    from .adaptive import checked_off_view

    checked_off_view(off_view)
    adaptive = level is None and (camera is not None or tolerance is not None)
    if not adaptive and not (isinstance(split, str) and split == "auto") and not (
            isinstance(split, (int, np.integer)) and not isinstance(split, bool) and split == 1):
        raise ValueError("split= applies to the adaptive mode (a camera or a tolerance); the uniform mode cuts "
                         f"every patch side into its level's segments (got split={split!r})")
    thread_count(threads)
    if level is not None and tolerance is not None:
        raise ValueError("level= is the uniform mode and tolerance= the adaptive one; give one")
    for name, v in (("cull", cull), ("two_sided", two_sided), ("tight_bounds", tight_bounds)):
        switch(v, name)
    if tolerance is not None and isinstance(tolerance, (bool, np.bool_)):
        raise TypeError(f"tolerance must be a number of scene units, got {tolerance!r}")
    if camera is None and (width, height) != (1024, 768):
        raise ValueError(f"width and height are the camera's image (got {width!r} x {height!r} without a camera)")
    if not adaptive:
        # what the uniform mode would ignore, given: refused (a user who set it expects an effect)
        ignored = [name for name, given in (("tolerance_px", tolerance_px != 0.5), ("cull", not cull),
                                            ("two_sided", not two_sided), ("off_view", off_view is not None),
                                            ("max_level", max_level is not None)) if given]
        if ignored:
            raise ValueError(f"{', '.join(ignored)} appl{'y' if len(ignored) > 1 else 'ies'} to the adaptive mode "
                             "(a camera or tolerance=, without level=); the uniform mode cuts every patch side "
                             "into its level's segments")
    if adaptive:
        if backend not in ("cpu", "auto"):
            raise ValueError("adaptive tessellation runs on the CPU backend; use backend='cpu' (or level=N)")
        from .adaptive import MAX_LEVEL, tessellate_adaptive

        return tessellate_adaptive(scene, camera, width, height, tolerance_px=tolerance_px, tolerance=tolerance,
                                   cull=cull, two_sided=two_sided, off_view=off_view,
                                   max_level=MAX_LEVEL if max_level is None else max_level, split=split,
                                   threads=threads, dtype=dtype, tight_bounds=tight_bounds,
                                   join_tolerance=join_tolerance)
    return _tessellate_uniform(scene, level, dtype, backend, threads, join_tolerance)


def append_polyhedra(scene, nvert, dtype, verts, norms, tris, pids, uvs):
    """Appends every polyhedron of the scene, fan-triangulated with flat normals and (u, v) =
    (0, 0), to the part lists (vertex indices offset by `nvert`); returns the new vertex count.
    Both tessellation modes make polyhedra this way. The core's corners are each face's
    vertices in order, in float32; float64 takes them from the polyhedron's own values."""
    from .errors import EvaluationError

    for p in scene.polyhedra:
        if p.face_count == 0:
            continue
        big = float(np.max(np.abs(p.vertices))) if len(p.vertices) else 0.0
        if np.dtype(dtype) == np.float32 and big > float(np.finfo(np.float32).max):
            raise EvaluationError(f"polyhedron {p.patch_index}: a vertex coordinate of {big:.3g} is beyond float32's "
                                  "range (3.4e38), which tessellation and rendering use; scale the scene down")
        m = _core.triangulate_polyhedron(p.vertices, p.face_offsets, p.face_indices)
        tris.append(m["triangles"].astype(np.int64) + nvert)
        pids.append(np.full(len(m["triangles"]), p.patch_index, dtype=np.int32))
        corners = np.asarray(p.vertices, np.float64)[np.asarray(p.face_indices)]
        verts.append(corners if np.dtype(dtype) == np.float64 else m["vertices"].astype(dtype))
        norms.append(m["normals"].astype(dtype))
        uvs.append(np.zeros((len(m["vertices"]), 2), np.float32))
        nvert += len(m["vertices"])
    return nvert


def _tessellate_uniform(scene, level, dtype, backend, threads, join_tolerance=1e-4) -> Mesh:
    from .adaptive import join_sides
    from .evaluation import evaluate, evaluate_triangles

    t0 = time.perf_counter()
    joins = join_sides(scene, join_tolerance)  # (checks join_tolerance before any work)
    # The pieces first (a bucket's patches of one level), so that the mesh's arrays are made
    # once, at their size, and each evaluation writes into its own rows of them: building parts
    # and concatenating them cost ten times the evaluation on large scenes.
    pieces, nvert, ntri = [], 0, 0
    starts = []  # per bucket, per patch: its first vertex and its grid's N
    for b in scene.buckets:
        levels = _levels(scene, b, level)
        starts.append((np.zeros(b.count, np.int64), levels + 1))
        for lv in np.unique(levels):
            sel = np.nonzero(levels == lv)[0]
            N = int(lv) + 1
            per = N * (N + 1) // 2 if b.triangular else N * N
            cells = (N - 1) ** 2 * (1 if b.triangular else 2)  # len(grid_triangles(N)), made below
            pieces.append((b, sel, N, per, cells, nvert, ntri))  # ... and its first vertex and triangle
            starts[-1][0][sel] = nvert + per * np.arange(len(sel))
            nvert += per * len(sel)
            ntri += cells * len(sel)
    if nvert > np.iinfo(np.int32).max:
        raise ValueError("the mesh would have more than 2^31 vertices; lower the level")
    # vertices and normals, uv, triangles and patch ids, and the evaluation's copy of a piece
    check_fits(nvert * (6 * np.dtype(dtype).itemsize + 8) + ntri * 16 + max((p[3] * len(p[1]) for p in pieces),
                                                                             default=0) * 48,
               f"a uniform mesh of {nvert:,} vertices and {ntri:,} triangles", "lower the level")
    poly_verts, poly_norms, poly_tris, poly_pids, poly_uvs = [], [], [], [], []
    total = append_polyhedra(scene, nvert, dtype, poly_verts, poly_norms, poly_tris, poly_pids, poly_uvs)
    if total > np.iinfo(np.int32).max:
        raise ValueError("the mesh would have more than 2^31 vertices; lower the level")
    ntotal = ntri + sum(len(t) for t in poly_tris)
    vertices, normals = np.empty((total, 3), dtype), np.empty((total, 3), dtype)
    uv = np.empty((total, 2), np.float32)
    triangles, patch_ids = np.empty((ntotal, 3), np.int32), np.empty(ntotal, np.int32)
    eval_s = 0.0
    for b, sel, N, per, cells, v0, f0 in pieces:
        local = triangle_grid_triangles(N) if b.triangular else grid_triangles(N)
        v1, f1 = v0 + per * len(sel), f0 + cells * len(sel)
        shape = (len(sel), per) if b.triangular else (len(sel), N, N)
        # float64 meshes from the float64 points (points_scaled: weights far from 1 scaled, the
        # same surface); the float32 copy moved the teapot's vertices by up to 6.7e-7, and
        # refused coordinates beyond float32's range
        wide = np.dtype(dtype) == np.float64
        ctrl = (b.points_scaled if wide else b.control_points(np.float32))[sel]
        ncp = None if b.normals is None else (b.normals if wide else b.normals32)[sel]
        te = time.perf_counter()
        fn = evaluate_triangles if b.triangular else evaluate
        fn(ctrl, grid=N, normals=True, dtype=dtype, backend=backend, threads=threads, normal_patches=ncp,
           out={"points": vertices[v0:v1].reshape(shape + (3,)), "normals": normals[v0:v1].reshape(shape + (3,))})
        if not b.triangular and ctrl.shape[-1] == 4:
            _polynomial_sides(ctrl, b.points_scaled[sel], N, dtype, backend, threads,
                              vertices[v0:v1].reshape(shape + (3,)))
        eval_s += time.perf_counter() - te
        offsets = (v0 + per * np.arange(len(sel), dtype=np.int64)).astype(np.int32)  # total fits in int32
        np.add(local[None, :, :], offsets[:, None, None], out=triangles[f0:f1].reshape(len(sel), len(local), 3))
        patch_ids[f0:f1].reshape(len(sel), len(local))[:] = b.patch_index[sel][:, None]
        uv[v0:v1].reshape(len(sel), per, 2)[:] = (triangle_grid_uv(N) if b.triangular else grid_uv(N))[None]
    joined = _join_grid_rows(scene, joins["joins"], starts, vertices)
    _collapsed_rows(scene, starts, vertices)
    _move_grid_corners(scene, joins["corner_moves"], starts, vertices)
    v, t = nvert, ntri
    for pv, pn, pt, pp, pu in zip(poly_verts, poly_norms, poly_tris, poly_pids, poly_uvs):
        vertices[v:v + len(pv)], normals[v:v + len(pv)], uv[v:v + len(pv)] = pv, pn, pu
        triangles[t:t + len(pt)], patch_ids[t:t + len(pt)] = pt, pp
        v, t = v + len(pv), t + len(pt)
    mesh = Mesh(vertices, normals, triangles, patch_ids, uv=uv)
    mesh.stats = {"vertices": int(len(mesh.vertices)), "triangles": int(len(mesh.triangles)),
                  "evaluate_ms": eval_s * 1e3, "total_ms": (time.perf_counter() - t0) * 1e3,
                  "level": None if level is None else int(level), "mode": "uniform",
                  "sides_joined": joined, "corners_moved": len(joins["corner_moves"]),
                  "join_gap": joins["gap"] if joined or len(joins["corner_moves"]) else 0.0,
                  "join_gap_ratio": joins["gap_ratio"] if joined or len(joins["corner_moves"]) else 0.0}
    return mesh


def _grid_side(triangular, N, side):
    """The indices, within a patch's grid of N points a side, of its vertices on `side` (the
    core's side order: tensor 0 v = 0, 1 u = 1, 2 v = 1, 3 u = 0; triangles 0 w = 0, 1 u = 0,
    2 v = 0), in the side's own direction."""
    t = np.arange(N)
    if triangular:  # row a, entry b at a * N - a (a - 1) / 2 + b (triangle_grid_uv's order)
        a, b = ((0 * t, t), (t, N - 1 - t), (t, 0 * t))[side]
        return a * N - a * (a - 1) // 2 + b
    i, j = ((t, 0 * t), (N - 1 + 0 * t, t), (t, N - 1 + 0 * t), (0 * t, t))[side]
    return i * N + j


def _join_grid_rows(scene, joins, starts, vertices):
    """The uniform mode's joined sides (adaptive.join_sides): a side that takes another's curve
    takes that side's grid row but its corners, bit for bit, where both have the same level
    (with other levels the two meet at other points anyway). The rows' normals stay each
    patch's. Returns how many sides took a row."""
    count = 0
    for bucket, patch, side, cbucket, cpatch, cside, opposite in np.asarray(joins, np.int64).reshape(-1, 7):
        first, n = starts[bucket][0][patch], int(starts[bucket][1][patch])
        cfirst, cn = starts[cbucket][0][cpatch], int(starts[cbucket][1][cpatch])
        if n != cn:
            continue
        src = cfirst + _grid_side(scene.buckets[cbucket].triangular, n, cside)
        # (the corners stay the patch's own: the same end points, and a rational patch's corner
        # is shared with its other side's neighbour too, which keeps its own)
        dst = first + _grid_side(scene.buckets[bucket].triangular, n, side)
        vertices[dst[1:-1]] = vertices[(src[::-1] if opposite else src)[1:-1]]
        count += 1
    return count


def _collapsed_rows(scene, starts, vertices):
    """The grid rows along a side collapsed to one point (a pole: every Euclidean control point
    on it the same, float64) set to that point, rounded to the mesh's precision, as the adaptive
    mode makes them: the grid's sum of equal points at other parameters can come out an ulp
    off, which Mesh.weld left as an edge of no length used by four triangles."""
    for b, (first, n) in zip(scene.buckets, starts):
        if b.count == 0:
            continue
        pts = b.points_scaled.reshape(b.count, -1, b.points_scaled.shape[-1])
        for side in range(3 if b.triangular else 4):
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                euclid = _euclidean(pts[:, _ctrl_side(b, side)])
            collapsed = np.all(euclid == euclid[:, :1], axis=(1, 2)) & np.all(np.isfinite(euclid[:, 0]), axis=1)
            for N in np.unique(n[collapsed]):
                sel = np.nonzero(collapsed & (n == N))[0]
                rows = first[sel, None] + _grid_side(b.triangular, int(N), side)[None, :]
                vertices[rows] = euclid[sel, :1] + 0.0  # (-0 as +0)


def _euclidean(points):
    """Homogeneous (..., 4) points divided (float64), or (..., 3) ones as they are."""
    return points[..., :3] / points[..., 3:] if points.shape[-1] == 4 else points


def _move_grid_corners(scene, moves, starts, vertices):
    """The uniform mode's moved corners (adaptive.join_sides' "corner_moves"): a grid corner
    at the Euclidean corner point of a patch (float64, as join_sides divides) where joined
    sides' end points differed takes the point every patch corner there takes, rounded to the
    mesh's precision; so does every vertex of a grid row along a side collapsed to that point
    (a pole: its row is that point, corners and all)."""
    if len(moves) == 0:
        return
    row = np.dtype((np.void, 3 * 8))
    key = lambda p: np.ascontiguousarray(p + 0.0).view(row).ravel()  # (-0 as +0, as join_sides compares)
    moved = dict(zip(key(moves[:, 0]).tolist(), moves[:, 1]))
    froms = np.array(list(moved), dtype=row)
    for b, (first, n) in zip(scene.buckets, starts):
        if b.count == 0:
            continue
        pts = b.points_scaled.reshape(b.count, -1, b.points_scaled.shape[-1])
        for side in range(3 if b.triangular else 4):
            idx = _ctrl_side(b, side)
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                euclid = _euclidean(pts[:, idx])
            collapsed = np.all(euclid == euclid[:, :1], axis=(1, 2))
            for end in (0, -1):
                hit = np.nonzero(np.isin(key(euclid[:, end]), froms))[0]
                for p, k in zip(hit, key(euclid[hit, end]).tolist()):
                    grid = _grid_side(b.triangular, int(n[p]), side)
                    at = grid if collapsed[p] else grid[[end]]
                    vertices[first[p] + at] = moved[k] + 0.0


def _ctrl_side(bucket, side):
    """The indices, within a patch's control points (flattened, BezierView order), of those on
    `side` (the core's side order, as _grid_side), in the side's own direction."""
    if bucket.triangular:
        return _grid_side(True, triangle_degree(bucket.points.shape[1]) + 1, side)
    m, n = bucket.points.shape[1], bucket.points.shape[2]
    t = np.arange(max(m, n))
    i, j = ((t[:m], 0 * t[:m]), (m - 1 + 0 * t[:n], t[:n]), (t[:m], n - 1 + 0 * t[:m]), (0 * t[:n], t[:n]))[side]
    return i * n + j


def _polynomial_sides(ctrl, ctrl64, N, dtype, backend, threads, points):
    """The rows of rational grids (`points`, (P, N, N, 3), of the homogeneous nets `ctrl`, the
    float32 or float64 copy the grids took of the float64 nets `ctrl64`) along sides whose
    weights are all one value, evaluated again from the polynomial net of the Euclidean points:
    such a side is that polynomial curve, and a polynomial patch across it evaluates it with the
    same arithmetic, so the two agree bit for bit where x w / w is x (weights 1 or powers of
    two), as in the adaptive mode (docs/LIMITS.md). The Euclidean points are divided in float64,
    as the adaptive mode divides, and then rounded to the grid's precision: divided in float32
    they missed the neighbour's float32 points even where x w / w is x (every case of a test
    at weights 3, 5 and 0.1). The rational grid divides by a weight sum that is 1 only to
    rounding. Every rational grid's four corners are those points too, whatever its sides: a
    corner is also on the crossing side, and a rational neighbour there must meet the same
    value (its grid's own corner, divided in float32, missed it by an ulp). A side whose own
    points are not all finite (a zero weight on it, or beyond float32's range) keeps its row;
    normals keep the rational surface's."""
    from .evaluation import evaluate

    w = ctrl64[..., 3]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        euclid = (ctrl64[..., :3] / ctrl64[..., 3:]).astype(ctrl.dtype)
    finite = np.all(np.isfinite(euclid), axis=-1)  # (P, m + 1, n + 1)
    for at in ((0, 0), (0, -1), (-1, 0), (-1, -1)):
        ok = finite[(slice(None),) + at]
        points[(np.nonzero(ok)[0],) + at] = euclid[(np.nonzero(ok)[0],) + at] + ctrl.dtype.type(0)  # (-0 as +0)
    # (weights along the side, and whether its points are finite; where its row is in the grid)
    sides = ((w[:, 0, :], finite[:, 0, :], np.s_[:, 0, :]), (w[:, -1, :], finite[:, -1, :], np.s_[:, -1, :]),
             (w[:, :, 0], finite[:, :, 0], np.s_[:, :, 0]), (w[:, :, -1], finite[:, :, -1], np.s_[:, :, -1]))
    one = [np.all(ws == ws[:, :1], axis=1) & (ws[:, 0] != 0) & np.all(fs, axis=1) for ws, fs, _ in sides]
    sel = np.nonzero(np.any(one, axis=0))[0]
    if len(sel) == 0:
        return
    nets = euclid[sel]
    # Points off the sides that are not finite would spoil every row (0 x inf): taken as 0 in
    # such nets, which leaves a side's row its own points' (the evaluation at v = 0 adds 0 x
    # the others). Nets that are finite throughout keep their values, and so their bits.
    nets[~np.all(np.isfinite(nets), axis=-1)] = 0
    poly = evaluate(nets, grid=N, dtype=dtype, backend=backend, threads=threads).points
    for (_, _, rows), o in zip(sides, one):
        keep = o[sel]
        points[(sel[keep],) + rows[1:]] = poly[(np.nonzero(keep)[0],) + rows[1:]]


__all__ = ["Mesh", "tessellate", "grid_triangles", "triangle_grid_triangles", "grid_uv", "triangle_grid_uv",
           "DEFAULT_LEVEL"]
