"""A rendered frame: the displayed image plus every buffer as NumPy arrays, and timings."""
from __future__ import annotations

import io
import os

import numpy as np

from .atomic_write import replacing
from .stream_write import write_all
from .errors import BezcoreError


class Frame:
    """``rgb`` (H, W, 3) uint8, top row first: the chosen ``view``. Float32 buffers:
    ``depth`` (H, W) view distance along the axis (inf on the background), ``position``
    (H, W, 3) and ``normal`` (H, W, 3) in view space (lit two-sided, turned to the side of its triangle the camera
    sees: at a silhouette the interpolated normal can lean a little away), ``albedo``
    (H, W, 3) linear, ``ao`` (H, W) (1: unoccluded; all ones without SSAO), ``shadow`` (H, W)
    visibility of the first shadowed light (1: lit), ``patch_id`` (H, W) int32 (-1: background,
    -2: the ground plane), ``uv`` (H, W, 2) the patch parameters (u, v) at each pixel,
    interpolated perspective-correct from the mesh's ``uv`` (NaN on the background; (0, 0) on
    polyhedra and on meshes without ``uv``; see :class:`~bezcore.Mesh`), ``shadow_map`` (S, S)
    the first light's depth map or None. Curvature views only (else None): ``curvature`` (H, W)
    the shown curvature per pixel (NaN on the background, 0 on the ground), ``curvature_degenerate``
    (H, W) bool where it is undefined (docs/CURVATURE.md).
    ``stats``: ``ms`` per pass in order, ``total_ms``, ``triangles``, ``pixels``, ...
    For an anaglyph, ``rgb`` is the red-cyan image and the buffers are the left eye's (the
    pass times add both eyes). With ``supersample=N`` the buffers (not ``shadow_map``) hold every
    sample, (N H, N W), and ``rgb`` is resolved from them; ``stats["covered_pixels"]`` counts the
    pixels with a sample on the surface.
    ``alpha`` (H, W) uint8: with ``transparent=True``, each pixel's opacity (the share of its
    samples on the surface or the ground; 255 where an overlay line or the legend's bar and labels
    are drawn, the glyphs' coverage for its boxless word "undefined" over the background),
    ``rgb`` then the colour of those samples alone; else None. ``rgba`` stacks the two.
    """

    def __init__(self, rgb, buffers, stats, view="composite", alpha=None):
        self.rgb = rgb
        self.alpha = alpha
        self.depth = buffers.get("depth")
        self.position = buffers.get("position")
        self.normal = buffers.get("normal")
        self.albedo = buffers.get("albedo")
        self.ao = buffers.get("ao")
        self.shadow = buffers.get("shadow")
        self.patch_id = buffers.get("patch_id")
        self.uv = buffers.get("uv")
        self.shadow_map = buffers.get("shadow_map")
        self.curvature = buffers.get("curvature")
        self.curvature_degenerate = buffers.get("curvature_degenerate")
        self.stats = stats
        self.view = view

    @property
    def width(self) -> int:
        return int(self.rgb.shape[1])

    @property
    def height(self) -> int:
        return int(self.rgb.shape[0])

    def __repr__(self):
        return f"Frame({self.width}x{self.height}, view={self.view!r}, {self.stats.get('total_ms', 0):.1f} ms)"

    @property
    def rgba(self):
        """(H, W, 4) uint8: ``rgb`` and ``alpha`` (all 255 without ``transparent=True``)."""
        alpha = self.alpha if self.alpha is not None else np.full(self.rgb.shape[:2], 255, np.uint8)
        return np.concatenate([self.rgb, alpha[..., None]], axis=2)

    def _image(self):
        try:
            from PIL import Image
        except ImportError as exc:  # pillow is a dependency; a broken install still gets a clear message
            raise BezcoreError("saving images needs Pillow: pip install pillow") from exc
        if self.alpha is not None:
            return Image.fromarray(np.ascontiguousarray(self.rgba), "RGBA")
        return Image.fromarray(np.ascontiguousarray(self.rgb), "RGB")

    def save(self, path, format=None):
        """Writes ``rgb`` (and ``alpha``, with ``transparent=True``: RGBA) as an image: to a file,
        which appears whole or not at all, or to a binary file object (``io.BytesIO``, an open
        file). The format is Pillow's for the name's suffix (PNG for .png, JPEG for .jpg, ...) or
        ``format=`` (a Pillow format name or a suffix: "png", "jpeg", "tif"), which a file
        object needs. ValueError for a format Pillow cannot write (with alpha: one that holds
        none, as JPEG). Returns the path, or the file object."""
        image = self._image()
        if isinstance(path, io.TextIOBase):
            raise TypeError("Frame.save writes bytes: open the file in binary mode ('wb'), or use io.BytesIO")
        if hasattr(path, "write"):
            fmt = image_format(None, alpha=self.alpha is not None, format=format)
            if _seekable(path):
                image.save(path, format=fmt)
            else:  # (a pipe: TIFF seeks back to write its directory, so the image is made in memory first)
                buf = io.BytesIO()
                image.save(buf, format=fmt)
                write_all(path, buf.getbuffer())
            return path
        path = os.fsdecode(os.fspath(path))
        fmt = image_format(path, alpha=self.alpha is not None, format=format, hint="; or format=")
        with replacing(path) as tmp:
            image.save(tmp, format=fmt)
        return path

    def _repr_png_(self):
        buf = io.BytesIO()
        self._image().save(buf, format="PNG")
        return buf.getvalue()


def _seekable(stream) -> bool:
    try:
        return bool(stream.seekable())
    except (AttributeError, OSError, ValueError):  # (no seekable(), or a closed stream: written as it comes)
        return False


def image_format(path, alpha=False, format=None, hint="", name=None) -> str:
    """The Pillow format that writes `path`: ``format`` (a Pillow format name or a suffix, "png",
    "jpg"), else the one for the path's suffix, as Image.save picks it; or ValueError naming the
    file: asked before a frame is rendered, not after. `path` None: a file object. `alpha`: the
    image has an alpha channel, which the format must hold. `hint` ends the list of suffixes in
    the message of a name Pillow has no format for (Frame.save: "; or format="). `name`: what
    the messages call a file object (the CLI's "standard output")."""
    from PIL import Image

    what = (name or "a file object") if path is None else repr(os.fsdecode(path))
    Image.init()
    if format is not None:
        if not isinstance(format, str):
            raise TypeError(f"format must be a str such as 'png', got {format!r}")
        fmt = Image.registered_extensions().get("." + format.lower().lstrip("."), format.upper())
        if fmt not in Image.SAVE:
            raise ValueError(f"cannot save an image as {what}: no image format is called {format!r} "
                             "('png', 'jpeg', 'tiff', ...)")
    elif path is None:
        raise ValueError("saving to a file object needs format= ('png', 'jpeg', 'tiff', ...)")
    else:
        ext = os.path.splitext(os.fsdecode(path))[1].lower()
        fmt = Image.registered_extensions().get(ext)
        if fmt is None or fmt not in Image.SAVE:
            raise ValueError(f"cannot save an image as {what}: "
                             + (f"no image format writes '{ext}' files" if ext else "the name has no suffix")
                             + f" (.png, .jpg, .tif, ...{hint})")
    buf = io.BytesIO()
    try:  # some formats take no RGB (XBM, Palm) or have no writer installed (HDF5, GRIB, BUFR)
        Image.new("RGB", PROBE_SIZE).save(buf, format=fmt)
    except Exception as e:  # (Pillow raises OSError, KeyError or ValueError, by format)
        raise ValueError(f"cannot save an image as {what}: Pillow cannot write it as {fmt} "
                         f"({e}); use .png, .jpg, .tif, ...") from None
    size = _size_read_back(buf)
    if size is not None and size != PROBE_SIZE:  # (icons: ICO and ICNS scale the image to their sizes)
        raise ValueError(f"cannot save an image as {what}: {fmt} files would not keep its size "
                         f"({PROBE_SIZE[0]}x{PROBE_SIZE[1]} read back as {size[0]}x{size[1]}); use .png, .jpg, .tif, ...")
    if alpha and not _keeps_alpha(fmt):
        raise ValueError(f"cannot save a transparent image as {what}: {fmt} files do not keep "
                         "its alpha (partial opacity); use .png or .tif")
    return fmt


#: The image a format is tried on: not square, wider than an icon.
PROBE_SIZE = (300, 7)


def _size_read_back(buf):
    """The size Pillow reads back from an image file in `buf`, or None where it cannot read
    the format (PDF, EPS without Ghostscript: then only the writer is known to work)."""
    from PIL import Image

    buf.seek(0)
    try:
        with Image.open(buf) as back:
            return back.size
    except Exception:
        return None


def _keeps_alpha(fmt) -> bool:
    """Whether Pillow writes and reads back an RGBA pixel of opacity 128 as `fmt` (JPEG refuses
    RGBA; GIF and PPM would drop or threshold it without a word)."""
    from PIL import Image

    buf = io.BytesIO()
    try:
        Image.new("RGBA", (1, 1), (10, 200, 30, 128)).save(buf, format=fmt)
        buf.seek(0)
        back = Image.open(buf)
        return back.mode in ("RGBA", "LA", "PA") and back.convert("RGBA").getpixel((0, 0))[3] == 128
    except Exception:  # (a format that cannot write or read RGBA)
        return False


__all__ = ["Frame", "image_format"]
