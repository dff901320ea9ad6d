"""Writing a Scene as BezierView `.bv` text that loads back to the same scene.

Numbers are written with Python's ``repr`` (the shortest text that parses back to the same
float64), so control points and weights survive bit for bit. Patches are written in file
order (``patch_index``); a group line goes before the first patch of its group, so each patch
loads back into the group it came from (a group is declared again wherever, in file order, a
patch belongs to a group declared before the current one: its patches are not contiguous, or
come before those of a group listed before it; it loads back as that many groups of the same
name and colour). Polyhedra (kind 1) are written with 0-based indices,
which is also how scenes loaded from OBJ/OFF become `.bv`.
"""
from __future__ import annotations

import os
import re
import warnings

import numpy as np

from .atomic_write import replacing
from .scene import DEFAULT_MAX_DEGREE, PatchKind

def _row_texts(points) -> list:
    """One text line per point (the last axis). Integral values under 1e15 as integers ("-0.0"
    keeps its sign), the rest as repr. Checked and classified as whole arrays: per value, the
    checks cost ten times the formatting (a 96,000-patch scene took 6 s)."""
    a = np.asarray(points, dtype=np.float64)
    a = a.reshape(-1, a.shape[-1])
    bad = ~np.isfinite(a)
    if bad.any():
        raise ValueError(f"cannot write a non-finite number ({a[bad][0]}) to a .bv file")
    integral = (a == np.trunc(a)) & (np.abs(a) < 1e15) & ~((a == 0) & np.signbit(a))
    width = a.shape[1]
    values, whole = a.ravel().tolist(), integral.ravel().tolist()
    texts = [repr(int(v)) if w else repr(v) for v, w in zip(values, whole)]
    return [" ".join(texts[i:i + width]) for i in range(0, len(texts), width)]


def _rows(points) -> str:
    return "\n".join(_row_texts(points))


#: What the parser takes for white space (cpp/src/text_scanner.cpp): only these split a name.
_PARSER_SPACE = "[ \t\n\r\f\v]+"


def _group_name(name: str) -> str:
    """A .bv group name is one token on the group line: white space becomes '_' (OBJ group
    names may hold spaces), an empty name 'unnamed'; a UserWarning says so (the scene's own
    name is not changed, the file's is)."""
    token = re.sub(_PARSER_SPACE, "_", name.strip(" \t\n\r\f\v")) or "unnamed"
    if token != name:
        warnings.warn(f"group name {name!r} written to .bv as {token!r} (a .bv group name is one token)",
                      UserWarning, stacklevel=5)
    return token


def _group_line(g) -> str:
    """(Group checked its colour index and hint when it was made: each is one the parser takes.)"""
    line = f"group {g.color} {_group_name(g.name)}"
    return line if g.subdivision is None else line + f" #{g.subdivision}"


def _patch_head(bucket) -> str:
    kind = bucket.kind
    for d in np.atleast_1d(bucket.degree).tolist() + np.atleast_1d(bucket.normal_degree or 1).tolist():
        if not 1 <= d <= DEFAULT_MAX_DEGREE:
            raise ValueError(f"cannot write a {bucket.kind.name} bucket of degree {bucket.degree}"
                             + (f" (normals {bucket.normal_degree})" if bucket.normal_degree else "")
                             + f" to .bv: the parser takes degrees 1 to {DEFAULT_MAX_DEGREE}")
    width = np.asarray(bucket.points).shape[-1]
    if width != (4 if kind == PatchKind.RATIONAL else 3):
        # the parser reads a kind's points by their count of numbers: a weight written where
        # none is expected would load as the next point's x (or fail), so refuse to write it
        what = ("rational triangular patches (homogeneous points) have no .bv kind; only tensor-product ones (kind 8)"
                if kind.triangular and width == 4 else
                f"kind {int(kind)} takes {4 if kind == PatchKind.RATIONAL else 3} numbers per point")
        first = f"patch {int(bucket.patch_index[0])}: " if bucket.count else ""
        raise ValueError(f"{first}cannot write a {bucket.kind.name} bucket with {width} numbers per control "
                         f"point to .bv: {what}")
    if kind in (PatchKind.TRIANGLE,):
        return f"{int(kind)} {bucket.degree}"
    if kind == PatchKind.PN_TRIANGLE:
        return f"{int(kind)} {bucket.degree} {bucket.normal_degree}"
    if kind == PatchKind.TENSOR:
        m, n = bucket.degree
        if m != n:
            raise ValueError(f"a kind-4 bucket must have equal degrees, got {bucket.degree}")
        return f"{int(kind)} {m}"
    if kind == PatchKind.PN_QUAD:
        (m, n), (nm, nn) = bucket.degree, bucket.normal_degree
        return f"{int(kind)} {m} {n} {nm} {nn}"
    m, n = bucket.degree  # TENSOR_GENERAL, RATIONAL
    return f"{int(kind)} {m} {n}"


def _bucket_texts(bucket) -> list:
    """Every patch of a bucket as text, its numbers formatted for the whole bucket at once."""
    head = _patch_head(bucket)
    parts = [np.asarray(bucket.points)] + ([np.asarray(bucket.normals)] if bucket.normals is not None else [])
    lines = [_row_texts(a) for a in parts]
    per = [len(rows) // max(bucket.count, 1) for rows in lines]
    return ["\n".join([head] + [ln for rows, n in zip(lines, per) for ln in rows[k * n:(k + 1) * n]])
            for k in range(bucket.count)]


def _polyhedron_text(p) -> str:
    faces = p.faces
    nv = len(p.vertices)
    for i, f in enumerate(faces):  # what the parser refuses is not written
        if len(f) < 3 or np.any((np.asarray(f) < 0) | (np.asarray(f) >= nv)):
            raise ValueError(f"polyhedron {p.patch_index}: face {i} is {np.asarray(f).tolist()}; .bv faces need at "
                             f"least 3 vertex indices from 0 to {nv - 1}")
    lines = [f"{int(PatchKind.POLYHEDRON)}", f"{len(p.vertices)} {len(faces)}"]
    if len(p.vertices):
        lines.append(_rows(p.vertices))
    lines += [" ".join([str(len(f))] + [str(int(i)) for i in f]) for f in faces]
    return "\n".join(lines)


def scene_to_bv(scene) -> str:
    """The scene as .bv text (see the module docstring)."""
    items = []  # (patch_index, order, group, text)
    for b in scene.buckets:
        texts = _bucket_texts(b)
        for k in range(b.count):
            items.append((int(b.patch_index[k]), len(items), int(b.group[k]), texts[k]))
    for p in scene.polyhedra:
        items.append((p.patch_index, len(items), int(p.group), _polyhedron_text(p)))
    if not items:
        raise ValueError("an empty scene cannot be written as .bv (the format needs at least one patch)")
    items.sort(key=lambda t: (t[0], t[1]))
    groups = scene.groups
    out, declared, current = [], 0, -1
    for _, _, g, text in items:
        if g != current:
            if g < 0:
                raise ValueError("a patch without a group follows grouped patches; .bv cannot say that")
            if g >= len(groups):
                raise ValueError(f"patch group {g} is not in scene.groups ({len(groups)} groups)")
            if g >= declared:
                # declare every group up to this one, in order, so group indices load back the same
                out += [_group_line(groups[j]) for j in range(declared, g + 1)]
                declared = g + 1
            else:
                # patches out of group order: the group is declared again (a second Group entry)
                warnings.warn(f"group {groups[g].name!r} written twice: a patch in file order belongs to it after "
                              "another group's (it loads back as two groups of that name)", UserWarning, stacklevel=4)
                out.append(_group_line(groups[g]))
            current = g
        out.append(text)
    out += [_group_line(groups[j]) for j in range(declared, len(groups))]
    return "\n".join(out) + "\n"


def save_bv(scene, path) -> str:
    """Writes ``scene`` to ``path`` as .bv; returns the path. The file appears whole or not at
    all (written beside it, then moved over it): OSError naming the path when it cannot be
    written, and the file there before is kept."""
    path = os.fspath(path)
    text = scene_to_bv(scene)
    try:
        with replacing(os.fsdecode(path)) as tmp, open(tmp, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
    except OSError as exc:
        raise type(exc)(exc.errno, f"cannot write '{os.fsdecode(path)}': {exc.strerror}", path) from exc
    return path


__all__ = ["scene_to_bv", "save_bv"]
