"""Pinhole cameras: a look-at view and a reversed-z, infinite-far perspective projection."""
from __future__ import annotations

import math
import numbers

import numpy as np

from .arguments import real
from .point_bounds import point_bounds


def _vec3(v, what):
    a = np.asarray(v, dtype=np.float64).reshape(-1)
    if a.shape != (3,):
        raise ValueError(f"{what} must have 3 components, got {np.shape(v)}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{what} must be finite, got {a.tolist()}")
    return a


def mul(a, b):
    """a @ b for the small matrices and vectors here, without BLAS: OpenBLAS's threads keep
    spinning after a call and would take cores from the renderer's own threads."""
    return np.einsum("ij,j->i" if np.ndim(b) == 1 else "ij,jk->ik", a, b)


def bounding_sphere(lo, hi):
    """Centre and radius of the sphere around an axis-aligned box (radius > 0)."""
    lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
    c = (lo + hi) / 2
    r = float(np.linalg.norm(hi - lo) / 2)
    return c, (r if r > 0 else 1.0)


def _in_range(v, what):
    """v, or beyond 2^+-500 (where its squares leave float64's range: lengths below 1e-154 or
    above 1e154 gave NaN) v times a power of two, the same direction, bit for bit."""
    v = np.asarray(v, np.float64)
    big = float(np.max(np.abs(v)))
    if not (math.isfinite(big) and big > 0):
        raise ValueError(f"{what} must be a finite, non-zero vector, got {v.tolist()}")
    # (ldexp: 2^1062, the factor for a subnormal 1e-320, is beyond float64 itself)
    return v if 2.0**-500 < big < 2.0**500 else np.ldexp(v, -math.frexp(big)[1])


def look_at(eye, target, up):
    """World -> view matrix: the camera at `eye` looks down its -z axis at `target`, +y is up."""
    with np.errstate(over="ignore", invalid="ignore"):
        f = _in_range(target - eye, "target - eye")
    up = _in_range(up, "up")
    f = f / np.linalg.norm(f)
    s = np.cross(f, up)
    if np.linalg.norm(s) < 1e-9 * np.linalg.norm(up):
        # up parallel to the view direction: any perpendicular will do
        alt = np.array([1.0, 0, 0]) if abs(f[0]) < 0.9 else np.array([0, 1.0, 0])
        s = np.cross(f, alt)
    s = s / np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -mul(m[:3, :3], eye)
    return m


#: the direction Camera.frame looks from by default (degrees about up from +x, and above the
#: horizontal), the CLI's too
DEFAULT_AZIMUTH, DEFAULT_ELEVATION = -60.0, 25.0


def checked_fov(fov) -> float:
    """A vertical field of view in degrees: a number (not a bool or a string) from 0.1 to 179."""
    if isinstance(fov, (bool, np.bool_)) or np.ndim(fov) != 0 or np.asarray(fov).dtype.kind not in "iuf":
        raise TypeError(f"fov must be a number of degrees, got {fov!r}")
    if not (0.1 <= float(fov) <= 179.0):
        raise ValueError(f"fov must be between 0.1 and 179 degrees, got {fov}")
    return float(fov)


class Camera:
    """A perspective camera: ``eye`` looking at ``target``, vertical field of view ``fov``
    degrees. ``near`` defaults to just in front of the scene (or a small fraction of its size
    when the eye is inside its bounds); depth is reversed-z with no far plane, so ``far`` is
    accepted for reference only."""

    def __init__(self, eye, target, up=(0, 0, 1), fov=40.0, near=None, far=None):
        self.eye = _vec3(eye, "eye")
        self.target = _vec3(target, "target")
        self.up = _vec3(up, "up")
        if np.array_equal(self.target, self.eye):  # compared, not normed: a norm of 1e300 warns of overflow
            raise ValueError("eye and target must differ")
        if not np.any(self.up):
            raise ValueError("up must not be zero")
        with np.errstate(over="ignore", invalid="ignore"):
            if not np.all(np.isfinite(self.target - self.eye)):
                raise ValueError(f"target - eye must be finite, got {self.target.tolist()} - {self.eye.tolist()}")
        self.fov = checked_fov(fov)
        for name, v in (("near", near), ("far", far)):
            if v is not None and (isinstance(v, bool) or not isinstance(v, numbers.Real)):
                raise TypeError(f"{name} must be a number, got {v!r}")
            if v is not None and not (math.isfinite(float(v)) and float(v) > 0):
                raise ValueError(f"{name} must be a positive finite number, got {v}")
        self.near = None if near is None else float(near)
        self.far = None if far is None else float(far)

    def __repr__(self):
        return f"Camera(eye={self.eye.tolist()}, target={self.target.tolist()}, fov={self.fov})"

    @classmethod
    def frame(cls, scene, azimuth=DEFAULT_AZIMUTH, elevation=DEFAULT_ELEVATION, *, fov=40.0, aspect=4 / 3, up=(0, 0, 1), margin=1.05):
        """A camera that fits the scene's bounds (a Scene, a Mesh, or a (lo, hi) pair) in view:
        looking at the centre from `azimuth` degrees about `up` (from +x) and `elevation`
        degrees above the horizontal, far enough that the bounding sphere fits both the vertical
        and the horizontal field of view (`aspect` = width / height)."""
        fov = checked_fov(fov)  # (each a number, as Camera() has them: "40" and "2" were taken)
        margin, aspect = real(margin, "margin", positive=True), real(aspect, "aspect", positive=True)
        az, el = math.radians(real(azimuth, "azimuth")), math.radians(real(elevation, "elevation"))
        lo, hi = _bounds_of(scene)
        c, r = bounding_sphere(lo, hi)
        upv = _in_range(_vec3(up, "up"), "up")  # (zero refused; huge or tiny scaled, as look_at)
        upv = upv / np.linalg.norm(upv)
        # a horizontal frame orthogonal to up
        ref = np.array([1.0, 0, 0]) if abs(upv[0]) < 0.9 else np.array([0, 1.0, 0])
        ex = ref - upv * float(np.sum(ref * upv))
        ex /= np.linalg.norm(ex)
        ey = np.cross(upv, ex)
        d = math.cos(el) * (math.cos(az) * ex + math.sin(az) * ey) + math.sin(el) * upv
        half = math.radians(fov) / 2
        half_h = math.atan(math.tan(half) * min(float(aspect), 1.0))
        dist = margin * r / math.sin(min(half, half_h))
        return cls(c + dist * d, c, up=up, fov=fov)

    def view_matrix(self):
        return look_at(self.eye, self.target, self.up)

    def near_for(self, center, radius):
        """The near plane used for a scene with this bounding sphere."""
        if self.near is not None:
            return self.near
        dist = float(np.linalg.norm(self.eye - center))
        return max(0.9 * (dist - radius), 1e-4 * radius)

    def projection(self, aspect, near):
        """View -> clip: reversed z (depth = near / distance: 1 at the near plane, 0 at infinity)."""
        f = 1.0 / math.tan(math.radians(self.fov) / 2)
        p = np.zeros((4, 4))
        p[0, 0], p[1, 1], p[2, 3], p[3, 2] = f / aspect, f, near, -1.0
        return p


def _bounds_of(obj):
    if hasattr(obj, "bounds"):
        return obj.bounds()
    if hasattr(obj, "vertices"):
        v = np.asarray(obj.vertices)
        if len(v) == 0:
            raise ValueError("an empty mesh has no bounds")
        return point_bounds([v])
    lo, hi = obj
    return np.asarray(lo, np.float64), np.asarray(hi, np.float64)


__all__ = ["Camera", "look_at", "bounding_sphere", "mul"]
