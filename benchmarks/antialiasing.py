"""Antialiasing (render's supersample=N) measured for accuracy and time against Mesa's llvmpipe
with MSAA, in one run (not a test).

A1, accuracy: a straight edge across a 1024x768 image (one large triangle facing the camera),
at 9 angles to the rows from 3 to 87 degrees (a sample pattern good at one angle can be poor at
another: MSAA's rotated grid favours edges near the axes). Each edge pixel's colour is turned back into the
fraction of it the triangle covers (decoded from sRGB, as light) and compared with the exact
area of the pixel on the triangle's side of the projected line (the unit square clipped by the
line, in float64): mean and largest error. bezcore at N = 1..4 (albedo view: one flat colour),
llvmpipe at 1 and 4 samples (a float render target that writes 1 inside, resolved by a
framebuffer blit: its mean is the covered share of its samples).

A2, time: the Utah teapot (level 16 mesh) at 1024x768, the best of --repeat calls. bezcore's
whole frame (shadows, SSAO, a ground plane) and its lit G-buffer alone (no shadows, no SSAO) at N = 1
to 4; llvmpipe a forward Blinn-Phong pass of the same mesh into an RGBA8 + depth target with 1
and 4 samples, blitted and read back. The ratios to one sample are the comparison: MSAA shades
once a pixel and tests coverage per sample, supersampling shades every sample.

The chart (--chart, needs matplotlib) puts each method's mean edge error against its time
relative to one sample (bezcore: the lit G-buffer frame; llvmpipe: its forward pass).

    python benchmarks/antialiasing.py [--json benchmarks/results/antialiasing.json] [--repeat 5]
                                      [--chart benchmarks/results/antialiasing.png]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

import bezcore
from bezcore.mesh import Mesh

W, H = 1024, 768
ANGLES = (3, 12, 18, 27, 38, 45, 60, 75, 87)  # degrees between the edge and the image's rows
CAMERA = bezcore.Camera((0, 0, 5), (0, 0, 0), up=(0, 1, 0), fov=40)


def edge_triangle(degrees):
    """A triangle in z = 0, seen from (0, 0, 5): only its edge A-B, through a point near the
    centre at `degrees` to the rows, crosses the view (the view is a similarity of the plane)."""
    t = np.radians(degrees)
    d, n = np.array([np.cos(t), np.sin(t), 0]), np.array([np.sin(t), -np.cos(t), 0])
    o = np.array([0.013, -0.021, 0])  # (the edge off the pixel grid's symmetry)
    return o - 8 * d, o + 8 * d, o + 40 * n


def decode(code):
    s = np.asarray(code, np.float64) / 255
    return np.where(s <= 0.04045, s / 12.92, ((s + 0.055) / 1.055) ** 2.4)


def screen(p):
    clip = CAMERA.projection(W / H, 1.0) @ CAMERA.view_matrix() @ np.append(p, 1.0)
    return np.array([(clip[0] / clip[3] * 0.5 + 0.5) * W, (0.5 - clip[1] / clip[3] * 0.5) * H])


def exact_area(A, B, C):
    """(H, W): each pixel's area on C's side of the line through A and B (top row first)."""
    a, b, c = screen(A), screen(B), screen(C)
    d = b - a
    n = np.array([-d[1], d[0]])
    if np.dot(c - a, n) < 0:
        n = -n
    area = np.zeros((H, W))
    ys, xs = np.mgrid[0:H, 0:W]
    dist = ((xs + 0.5 - a[0]) * n[0] + (ys + 0.5 - a[1]) * n[1]) / np.hypot(*n)
    area[dist > 1] = 1.0
    for y, x in zip(*np.nonzero(np.abs(dist) <= 1)):  # the band the line may cross: clip the square
        poly = [(x, y), (x + 1, y), (x + 1, y + 1), (x, y + 1)]
        out = []
        for p, q in zip(poly, poly[1:] + poly[:1]):
            fp, fq = np.dot(np.subtract(p, a), n), np.dot(np.subtract(q, a), n)
            if fp >= 0:
                out.append(p)
            if (fp >= 0) != (fq >= 0):
                t = fp / (fp - fq)
                out.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
        if len(out) >= 3:
            px, py = np.array(out).T
            area[y, x] = 0.5 * abs(np.dot(px, np.roll(py, 1)) - np.dot(py, np.roll(px, 1)))
    return area


def edge_mesh(A, B, C):
    v = np.array([A, B, C], np.float32)
    n = np.tile(np.array([0, 0, 1], np.float32), (3, 1))
    return Mesh(v, n, np.array([[0, 1, 2]], np.int32), np.zeros(1, np.int32))


def errors(shown, area):
    band = (area > 1e-9) & (area < 1 - 1e-9)
    e = np.abs(shown - area)[band]
    return {"edge_pixels": int(band.sum()), "mean_error": float(e.mean()), "max_error": float(e.max()),
            "outside_band_wrong": int(np.count_nonzero(np.abs(shown - area)[~band] > 1e-6))}


def bezcore_edge(n, triangle, area):
    f = bezcore.render(edge_mesh(*triangle), W, H, camera=CAMERA, supersample=n, ssao=False, shadows=False, view="albedo",
                       albedo=(0.8, 0.3, 0.1))
    inside = decode(f.rgb[area == 1][0, 2])
    shown = (decode(f.rgb[..., 2]) - 1.0) / (inside - 1.0)  # blue: the channel farthest from the white background
    return errors(shown, area)


def gl_projection(camera, near, far, w, h):
    f = 1 / np.tan(np.radians(camera.fov) / 2)
    return np.array([[f * h / w, 0, 0, 0], [0, f, 0, 0],
                     [0, 0, (far + near) / (near - far), 2 * far * near / (near - far)], [0, 0, -1, 0]])


FLAT_VS = """
#version 330
uniform mat4 mvp; in vec3 in_pos;
void main() { gl_Position = mvp * vec4(in_pos, 1.0); }"""
FLAT_FS = """
#version 330
out vec4 color; void main() { color = vec4(1.0); }"""
LIT_VS = """
#version 330
uniform mat4 mvp; uniform mat4 view; in vec3 in_pos; in vec3 in_nrm;
out vec3 v_pos; out vec3 v_nrm;
void main() { v_pos = (view * vec4(in_pos, 1.0)).xyz; v_nrm = mat3(view) * in_nrm; gl_Position = mvp * vec4(in_pos, 1.0); }"""
LIT_FS = """
#version 330
uniform vec3 light_dir; in vec3 v_pos; in vec3 v_nrm; out vec4 color;
void main() {
    vec3 N = normalize(v_nrm); if (!gl_FrontFacing) N = -N;
    vec3 V = normalize(-v_pos), Hv = normalize(light_dir + V), A = vec3(0.62, 0.66, 0.75);
    float nl = max(dot(N, light_dir), 0.0);
    vec3 c = A * 0.15 + A * nl + (nl > 0.0 ? 0.25 * pow(max(dot(N, Hv), 0.0), 40.0) : 0.0);
    color = vec4(pow(clamp(c, 0.0, 1.0), vec3(1.0 / 2.4)), 1.0);
}"""


def llvmpipe(triangles, areas, teapot, repeat):
    import moderngl

    ctx = moderngl.create_standalone_context(backend="egl")
    out = {"renderer": ctx.info["GL_RENDERER"], "max_samples": int(ctx.max_samples), "edge": {}, "teapot_ms": {}}
    mvp = gl_projection(CAMERA, 1.0, 100.0, W, H) @ CAMERA.view_matrix()
    prog = ctx.program(vertex_shader=FLAT_VS, fragment_shader=FLAT_FS)
    prog["mvp"].write(mvp.T.astype("f4").tobytes())
    one = ctx.framebuffer(color_attachments=[ctx.texture((W, H), 1, dtype="f4")])
    for samples in (0, 4):  # 0: one sample, no MSAA
        fbo = ctx.framebuffer(color_attachments=[ctx.renderbuffer((W, H), 1, samples=samples, dtype="f4")])
        rows = []
        for tri, area in zip(triangles, areas):
            vao = ctx.vertex_array(prog, [(ctx.buffer(np.array(tri, "f4").tobytes()), "3f", "in_pos")])
            fbo.use()
            fbo.clear(0, 0, 0, 0)
            vao.render(moderngl.TRIANGLES)
            ctx.copy_framebuffer(one, fbo)
            shown = np.frombuffer(one.read(components=1, dtype="f4"), np.float32).reshape(H, W)[::-1]
            rows.append(errors(shown.astype(np.float64), area))
        out["edge"][max(samples, 1)] = rows

    cam = bezcore.Camera.frame(teapot, aspect=W / H)
    v = teapot.vertices
    c, r = bezcore.camera.bounding_sphere(v.min(0), v.max(0))
    view = cam.view_matrix()
    proj = gl_projection(cam, cam.near_for(c, r), float(np.linalg.norm(cam.eye - c) + 2 * r), W, H)
    lit = ctx.program(vertex_shader=LIT_VS, fragment_shader=LIT_FS)
    lit["mvp"].write((proj @ view).T.astype("f4").tobytes())
    lit["view"].write(view.T.astype("f4").tobytes())
    ld = view[:3, :3] @ np.array([0.4, -0.5, 0.75])
    lit["light_dir"].value = tuple((ld / np.linalg.norm(ld)).tolist())
    vbo = ctx.buffer(np.hstack([teapot.vertices, teapot.normals]).astype("f4").tobytes())
    tvao = ctx.vertex_array(lit, [(vbo, "3f 3f", "in_pos", "in_nrm")], ctx.buffer(teapot.triangles.astype("i4").tobytes()))
    rgb = ctx.framebuffer(color_attachments=[ctx.texture((W, H), 4)])
    for samples in (0, 4):
        fbo = ctx.framebuffer(color_attachments=[ctx.renderbuffer((W, H), 4, samples=samples)],
                              depth_attachment=ctx.depth_renderbuffer((W, H), samples=samples))

        def frame():
            fbo.use()
            ctx.enable(moderngl.DEPTH_TEST)
            fbo.clear(1, 1, 1, 1, depth=1.0)
            tvao.render(moderngl.TRIANGLES)
            ctx.copy_framebuffer(rgb, fbo)
            return rgb.read(components=3)

        frame()  # warm-up: shader compilation
        times = []
        for _ in range(repeat):
            t = time.perf_counter()
            frame()
            times.append((time.perf_counter() - t) * 1e3)
        out["teapot_ms"][max(samples, 1)] = min(times)
    ctx.release()
    return out


def bezcore_teapot(scene, mesh, n, repeat, full):
    kw = dict(ground=True) if full else dict(ssao=False, shadows=False)
    times = []
    for _ in range(repeat):
        f = bezcore.render(scene, W, H, mesh=mesh, supersample=n, **kw)
        times.append(f.stats["total_ms"])
    return min(times)


def summary(rows):
    """One line of the edge errors over the angles."""
    means = [r["mean_error"] for r in rows]
    return (f"edge error mean {np.mean(means):.4f} (by angle {min(means):.4f} to {max(means):.4f}), "
            f"max {max(r['max_error'] for r in rows):.4f}; {sum(r['edge_pixels'] for r in rows)} edge pixels, "
            f"{sum(r['outside_band_wrong'] for r in rows)} wrong off the edges")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    here = Path(__file__).resolve().parent
    ap.add_argument("--json", default=str(here / "results" / "antialiasing.json"))
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--chart", default=str(here / "results" / "antialiasing.png"))
    args = ap.parse_args()
    triangles = [edge_triangle(a) for a in ANGLES]
    areas = [exact_area(*t) for t in triangles]
    result = {"machine": platform.machine(), "cpus": os.cpu_count(), "load": os.getloadavg()[0],
              "size": f"{W}x{H}", "angles": ANGLES, "bezcore": {"edge": {}, "frame_ms": {}, "lit_ms": {}}}
    for n in (1, 2, 3, 4):
        result["bezcore"]["edge"][n] = rows = [bezcore_edge(n, t, a) for t, a in zip(triangles, areas)]
        print(f"bezcore supersample={n} ({n * n} samples): " + summary(rows))
    scene = bezcore.load(bezcore.examples.path("teapot"))
    mesh = bezcore.tessellate(scene, level=16)
    for n in (1, 2, 3, 4):
        full = result["bezcore"]["frame_ms"][n] = bezcore_teapot(scene, mesh, n, args.repeat, True)
        lit = result["bezcore"]["lit_ms"][n] = bezcore_teapot(scene, mesh, n, args.repeat, False)
        print(f"bezcore supersample={n}: teapot frame {full:.1f} ms ({full / result['bezcore']['frame_ms'][1]:.2f}x), "
              f"lit G-buffer only {lit:.1f} ms ({lit / result['bezcore']['lit_ms'][1]:.2f}x)")
    try:
        peer = llvmpipe(triangles, areas, mesh, args.repeat)
    except Exception as e:  # (moderngl or EGL missing: the rows are left out, and the JSON says why)
        peer = {"skipped": f"{type(e).__name__}: {e}"}
        print(f"llvmpipe skipped: {peer['skipped']}")
    else:
        for s, rows in peer["edge"].items():
            print(f"llvmpipe MSAA {s} sample(s): " + summary(rows))
        t1 = peer["teapot_ms"][1]
        for s, t in peer["teapot_ms"].items():
            print(f"llvmpipe {s} sample(s): teapot forward pass {t:.1f} ms ({t / t1:.2f}x)")
    result["llvmpipe"] = peer
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {args.json}")
    if args.chart:
        chart(result, args.chart)
        print(f"wrote {args.chart}")


def chart(result, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    ours = result["bezcore"]
    ns = sorted(ours["edge"])
    x = [ours["lit_ms"][n] / ours["lit_ms"][1] for n in ns]
    y = [np.mean([r["mean_error"] for r in ours["edge"][n]]) for n in ns]
    ax.plot(x, y, "o-", label="bezcore supersample=N (N x N samples)")
    for n, xi, yi in zip(ns, x, y):
        ax.annotate(f"{n * n}", (xi, yi), textcoords="offset points", xytext=(5, 5))
    peer = result["llvmpipe"]
    if "edge" in peer:
        ss = sorted(peer["edge"])
        px = [peer["teapot_ms"][s] / peer["teapot_ms"][1] for s in ss]
        py = [np.mean([r["mean_error"] for r in peer["edge"][s]]) for s in ss]
        ax.plot(px, py, "s--", label=f"llvmpipe MSAA ({peer['renderer'].split(' (')[0]})")
        for s, xi, yi in zip(ss, px, py):
            ax.annotate(f"{s}", (xi, yi), textcoords="offset points", xytext=(5, -12))
    ax.set_xscale("log")
    ax.set_xlabel("time of a frame / time with one sample (teapot, 1024x768)")
    ax.set_ylabel("mean |covered fraction - exact area| on edge pixels")
    ax.set_title("Antialiasing: accuracy against time (samples a pixel marked)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


if __name__ == "__main__":
    main()
