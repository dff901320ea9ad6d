"""Which side of a triangle is its front, for two-sided lighting.

The rasterizer turns a pixel's normal to the camera by the triangle's winding on screen (a
triangle seen clockwise is seen from the back, as OpenGL's two-sided lighting does). That reads
the winding and the normals as one convention: counter-clockwise about the normal (Mesh's
contract). A triangle wound the other way about its own vertex normals (a mesh with inward
normals, a clockwise OBJ, a tessellation folded at a pole) would have its normals turned away
from the camera and be lit from behind: black where the light shines on it. So, lit two-sided,
such a triangle is drawn with two corners swapped (the core's loop, render/normal_winding.cpp).
One-sided, the winding decides what is culled and stays as it is.
"""
import numpy as np

from . import _core


def wound_by_normals(vertices, normals, triangles, threads=0):
    """`triangles` (T, 3) int32, with the second and third corners swapped in the rows whose
    vertex normals (their sum) point against the face normal (corners counter-clockwise); the
    same array when none does. Rows whose sum is perpendicular to the face, or that have no
    area, stay. ValueError for an index outside the vertices or normals of another length."""
    return _core.wound_by_normals(np.ascontiguousarray(vertices, np.float32), np.ascontiguousarray(normals, np.float32),
                                  np.ascontiguousarray(triangles, np.int32), threads)


__all__ = ["wound_by_normals"]
