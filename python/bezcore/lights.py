"""Lights: directional (with an orthographic shadow map fitted to the scene) and point lights
(with a perspective shadow map: one frustum around the scene)."""
from __future__ import annotations

import logging
import math

import numpy as np

from .arguments import colour, real, switch
from .camera import _in_range, _vec3, look_at, mul


def _emission(light, color, intensity, shadows):
    """The colour, intensity and shadow switch every light has, checked (shadows="no" was taken
    as true, and intensity=None failed inside float())."""
    light.color = colour(color, "color")
    light.intensity = real(intensity, "intensity", non_negative=True)
    light.shadows = switch(shadows, "shadows")


class DirectionalLight:
    """Light from infinitely far away travelling along ``direction`` (e.g. (0, 0, -1): straight
    down), of linear ``color`` times ``intensity``; casts shadows unless ``shadows=False``."""

    def __init__(self, direction, color=(1.0, 1.0, 1.0), intensity=1.0, shadows=True):
        d = _vec3(direction, "direction")
        if not np.any(d):
            raise ValueError("direction must not be zero")
        d = _in_range(d, "direction")  # (a power of two first: the norm of 1e200 overflowed, of 1e-200 was 0)
        self.direction = d / np.linalg.norm(d)
        _emission(self, color, intensity, shadows)

    def __repr__(self):
        return f"DirectionalLight(direction={self.direction.round(4).tolist()}, intensity={self.intensity})"

    def shadow_frame(self, center, radius, size):
        """World -> light clip (orthographic, reversed z: nearer the light is larger), for a
        scene inside the sphere (center, radius); with texel width and z units per world unit."""
        eye = center - self.direction * (2.0 * radius)
        view = look_at(eye, center, np.array([0.0, 0.0, 1.0]))
        proj = np.zeros((4, 4))
        # view z runs from -radius (nearest) to -3 radius (farthest): clip z from 1 to 1/3
        proj[0, 0] = proj[1, 1] = 1.0 / radius
        proj[2, 2] = 1.0 / (3.0 * radius)
        proj[2, 3] = 4.0 / 3.0
        proj[3, 3] = 1.0
        return mul(proj, view), self.finest_texel(center, radius, size), 1.0 / (3.0 * radius)

    def finest_texel(self, center, radius, size):
        """The world width of a shadow-map texel (the same everywhere: orthographic)."""
        return 2.0 * radius / size


class PointLight:
    """Light from ``position`` in all directions, without distance falloff; casts shadows
    unless ``shadows=False``. The shadow map is one perspective frustum from the light around
    the scene's bounding sphere, so a light inside that sphere casts no shadows (logged)."""

    def __init__(self, position, color=(1.0, 1.0, 1.0), intensity=1.0, shadows=True):
        self.position = _vec3(position, "position")
        _emission(self, color, intensity, shadows)

    def __repr__(self):
        return f"PointLight(position={self.position.tolist()}, intensity={self.intensity})"

    def shadow_frame(self, center, radius, size):
        """World -> light clip (perspective, reversed z: clip z = near / distance), the near
        plane and tan of the half field of view; None when the light is inside the sphere."""
        frustum = self._frustum(center, radius, size)
        if frustum is None:
            logging.getLogger("bezcore").warning("point light at %s is inside the scene's bounding sphere: no "
                                                 "shadows", self.position.tolist())
            return None
        near, tan_half = frustum
        view = look_at(self.position, center, np.array([0.0, 0.0, 1.0]))
        proj = np.zeros((4, 4))
        proj[0, 0] = proj[1, 1] = 1.0 / tan_half
        proj[2, 3], proj[3, 2] = near, -1.0
        return mul(proj, view), near, tan_half

    def finest_texel(self, center, radius, size):
        """The least world width of a shadow-map texel over the sphere (at its near side), or
        None: no shadow map."""
        frustum = self._frustum(center, radius, size)
        return None if frustum is None else 2.0 * frustum[1] * frustum[0] / size

    def _frustum(self, center, radius, size):
        """The shadow frustum's near plane and tan of the half field of view around the
        sphere; None when the light is inside it."""
        d = float(np.linalg.norm(center - self.position))
        if d <= 1.001 * radius:
            return None
        tan_half = math.tan(math.asin(radius / d)) * (1 + 2.0 / size)  # a texel of margin on every side
        return 0.99 * (d - radius), tan_half


def default_lights(camera):
    """A key light from above the camera's left shoulder (shadowed) and a soft fill from the
    right (unshadowed), placed relative to the view so every framing looks lit."""
    view = camera.view_matrix()
    right, up, back = view[0, :3], view[1, :3], view[2, :3]
    world_up = camera.up / np.linalg.norm(camera.up)
    key_from = 0.55 * back - 0.45 * right + 1.0 * world_up
    fill_from = 0.8 * back + 0.9 * right + 0.1 * up
    return [DirectionalLight(-key_from, intensity=0.9, shadows=True),
            DirectionalLight(-fill_from, intensity=0.3, shadows=False)]


__all__ = ["DirectionalLight", "PointLight", "default_lights"]
