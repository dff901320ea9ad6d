"""Which side of a triangle is its front, for two-sided lighting.

The rasterizer turns a pixel's normal to the camera by the triangle's winding on screen (a
triangle seen clockwise is seen from the back, as OpenGL's two-sided lighting does). That reads
the winding and the normals as one convention: counter-clockwise about the normal (Mesh's
contract). A triangle wound the other way about its own vertex normals (a mesh with inward
normals, a clockwise OBJ, a tessellation folded at a pole) would have its normals turned away
from the camera and be lit from behind: black where the light shines on it. So, lit two-sided,
such a triangle is drawn with two corners swapped. One-sided, the winding decides what is culled
and stays as it is.
"""
import numpy as np


def wound_by_normals(vertices, normals, triangles):
    """`triangles` (T, 3), with the second and third corners swapped in the rows whose vertex
    normals (their sum) point against the face normal (corners counter-clockwise); the same
    array when none does. Rows whose sum is perpendicular to the face, or has no area, stay."""
    if not len(triangles):
        return triangles
    v = np.asarray(vertices, np.float64)
    n = np.asarray(normals, np.float64)
    t = triangles
    face = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
    against = np.einsum("ij,ij->i", face, n[t[:, 0]] + n[t[:, 1]] + n[t[:, 2]]) < 0
    if not against.any():
        return triangles
    out = np.array(triangles, copy=True)
    out[against, 1], out[against, 2] = triangles[against, 2], triangles[against, 1]
    return out


__all__ = ["wound_by_normals"]
