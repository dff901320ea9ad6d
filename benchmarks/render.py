"""Rendering speed, measured in one run (not a test).

R1: the Utah teapot (level 16, 16,384 triangles + a ground plane) at 1920x1080 with every pass
on (2048^2 shadow map with PCF 3x3, G-buffer, two lights, SSAO 16 samples at half resolution,
depth-aware blur, composite): the best of --repeat runs, ms per pass, at 1 and 2 threads.
The tessellation is made once and reused (its time is reported separately). Where an OpenCL
device is present (--no-opencl skips it), also the same frame with backend="opencl": ms per
pass from OpenCL profiling events, plus the transfers ("opencl_transfer").

R2: a fixed mesh of about 1M triangles (the teapot at level 128) at 1920x1080: the G-buffer
pass alone, and G-buffer + lighting (one unshadowed directional light, Blinn-Phong), against
Mesa's llvmpipe doing the equivalent work through moderngl (a standalone EGL context in the
same process: the same mesh in a static vertex buffer, one pass writing depth, view-space
position, normal, albedo and patch id to render targets, then a full-screen lighting pass
reading them). Skipped, with a note in the JSON, when moderngl or EGL is missing.

Writes JSON and one small image per view (the views at 480x270, so the repository stays small).

    python benchmarks/render.py [--json benchmarks/results/render.json] [--repeat 5]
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

GBUFFER_VS = """
#version 330
uniform mat4 mvp; uniform mat4 view;
in vec3 in_pos; in vec3 in_nrm; in int in_pid;
out vec3 v_pos; out vec3 v_nrm; flat out int v_pid;
void main() {
    v_pos = (view * vec4(in_pos, 1.0)).xyz;
    v_nrm = mat3(view) * in_nrm;
    v_pid = in_pid;
    gl_Position = mvp * vec4(in_pos, 1.0);
}"""
GBUFFER_FS = """
#version 330
in vec3 v_pos; in vec3 v_nrm; flat in int v_pid;
layout(location = 0) out vec4 o_pos;
layout(location = 1) out vec4 o_nrm;
layout(location = 2) out vec4 o_alb;
layout(location = 3) out int o_pid;
void main() {
    vec3 n = normalize(v_nrm);
    if (!gl_FrontFacing) n = -n;  // two-sided, as bezcore
    o_pos = vec4(v_pos, 1.0); o_nrm = vec4(n, 0.0); o_alb = vec4(0.62, 0.66, 0.75, 1.0); o_pid = v_pid;
}"""
LIGHT_VS = """
#version 330
in vec2 in_xy; void main() { gl_Position = vec4(in_xy, 0.0, 1.0); }"""
LIGHT_FS = """
#version 330
uniform sampler2D t_pos; uniform sampler2D t_nrm; uniform sampler2D t_alb; uniform vec3 light_dir;
out vec4 color;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec3 P = texelFetch(t_pos, p, 0).xyz, N = texelFetch(t_nrm, p, 0).xyz, A = texelFetch(t_alb, p, 0).rgb;
    vec3 V = normalize(-P), H = normalize(light_dir + V);
    float nl = max(dot(N, light_dir), 0.0);
    vec3 c = A * 0.15 + A * nl + (nl > 0.0 ? 0.25 * pow(max(dot(N, H), 0.0), 40.0) : 0.0);
    color = vec4(pow(clamp(c, 0.0, 1.0), vec3(1.0 / 2.2)), 1.0);
}"""


def llvmpipe_r2(mesh, camera, w, h, repeat):
    """ms for the G-buffer pass and G-buffer + lighting on Mesa's llvmpipe (moderngl, EGL)."""
    import moderngl

    ctx = moderngl.create_standalone_context(backend="egl")
    renderer = ctx.info["GL_RENDERER"]
    view = camera.view_matrix()
    c, r = bezcore.camera.bounding_sphere(mesh.vertices.min(0), mesh.vertices.max(0))
    near = camera.near_for(c, r)
    # an ordinary OpenGL projection (GL's depth convention), same field of view
    f = 1 / np.tan(np.radians(camera.fov) / 2)
    far = float(np.linalg.norm(camera.eye - c) + 2 * r)
    proj = np.array([[f * h / w, 0, 0, 0], [0, f, 0, 0],
                     [0, 0, (far + near) / (near - far), 2 * far * near / (near - far)], [0, 0, -1, 0]])
    prog = ctx.program(vertex_shader=GBUFFER_VS, fragment_shader=GBUFFER_FS)
    prog["mvp"].write((proj @ view).T.astype("f4").tobytes())
    prog["view"].write(view.T.astype("f4").tobytes())
    pids = np.zeros(len(mesh.vertices), np.int32)
    pids[mesh.triangles[:, 0]] = mesh.patch_ids
    vbo = ctx.buffer(np.hstack([mesh.vertices, mesh.normals]).astype("f4").tobytes())
    pbo = ctx.buffer(pids.tobytes())
    ibo = ctx.buffer(mesh.triangles.astype("i4").tobytes())
    vao = ctx.vertex_array(prog, [(vbo, "3f 3f", "in_pos", "in_nrm"), (pbo, "i", "in_pid")], ibo)
    targets = [ctx.texture((w, h), 4, dtype="f4"), ctx.texture((w, h), 4, dtype="f4"), ctx.texture((w, h), 4),
               ctx.texture((w, h), 1, dtype="i4")]
    fbo = ctx.framebuffer(color_attachments=targets, depth_attachment=ctx.depth_texture((w, h)))
    lprog = ctx.program(vertex_shader=LIGHT_VS, fragment_shader=LIGHT_FS)
    for i, name in enumerate(("t_pos", "t_nrm", "t_alb")):
        lprog[name].value = i
    ld = view[:3, :3] @ np.array([0.4, -0.5, 0.75])
    lprog["light_dir"].value = tuple((ld / np.linalg.norm(ld)).tolist())
    quad = ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], "f4").tobytes())
    lvao = ctx.vertex_array(lprog, [(quad, "2f", "in_xy")])
    out = ctx.framebuffer(color_attachments=[ctx.texture((w, h), 4)])

    def gbuffer():
        fbo.use()
        ctx.enable(moderngl.DEPTH_TEST)
        fbo.clear(0, 0, 0, 0, depth=1.0)
        vao.render(moderngl.TRIANGLES)

    def lighting():
        out.use()
        ctx.disable(moderngl.DEPTH_TEST)
        for i in range(3):
            targets[i].use(i)
        lvao.render(moderngl.TRIANGLES)

    def best(fn):
        times = []
        for _ in range(repeat):
            t = time.perf_counter()
            fn()
            ctx.finish()
            times.append((time.perf_counter() - t) * 1e3)
        return min(times)

    best(gbuffer)  # warm-up: shader compilation
    g = best(gbuffer)
    gl = best(lambda: (gbuffer(), lighting()))
    covered = int((np.frombuffer(targets[3].read(), np.int32) != 0).sum())
    ctx.release()
    return {"renderer": renderer, "gbuffer_ms": g, "gbuffer_lighting_ms": gl, "covered_pixels": covered}


def bezcore_r2(mesh, camera, w, h, threads, repeat):
    light = [bezcore.DirectionalLight(-np.array([0.4, -0.5, 0.75]) @ camera.view_matrix()[:3, :3], shadows=False)]
    g, gl = [], []
    for _ in range(repeat):
        f = bezcore.render(mesh, w, h, camera=camera, lights=light, ssao=False, shadows=False, threads=threads)
        g.append(f.stats["ms"]["gbuffer"])
        gl.append(f.stats["ms"]["gbuffer"] + f.stats["ms"]["lighting"])
    return {"threads": threads, "gbuffer_ms": min(g), "gbuffer_lighting_ms": min(gl),
            "covered_pixels": f.stats["covered_pixels"]}


def best_frame(scene, mesh, w, h, threads, repeat, backend="cpu"):
    best = None
    for _ in range(repeat):
        f = bezcore.render(scene, w, h, ground=True, threads=threads, mesh=mesh, backend=backend)
        if best is None or f.stats["total_ms"] < best.stats["total_ms"]:
            best = f
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    here = Path(__file__).resolve().parent
    ap.add_argument("--json", default=str(here / "results" / "render.json"))
    ap.add_argument("--images", default=str(here / "results"))
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--size", default="1920x1080")
    ap.add_argument("--no-opencl", action="store_true", help="skip the OpenCL row of R1")
    args = ap.parse_args()
    w, h = (int(v) for v in args.size.split("x"))
    scene = bezcore.load(bezcore.examples.path("teapot"))
    t = time.perf_counter()
    mesh = bezcore.tessellate(scene, level=16)
    tess_ms = (time.perf_counter() - t) * 1e3
    rows = []
    for threads in (1, 2):
        f = best_frame(scene, mesh, w, h, threads, args.repeat)
        passes = {k: v for k, v in f.stats["ms"].items() if k != "tessellate"}
        rows.append({"threads": threads, "ms": passes, "passes_ms": sum(passes.values()),
                     "total_ms": f.stats["total_ms"]})
        print(f"{threads} thread(s): " + ", ".join(f"{k} {v:.1f}" for k, v in passes.items())
              + f"; passes {rows[-1]['passes_ms']:.1f} ms, call {f.stats['total_ms']:.1f} ms")
    from bezcore.backends import opencl as ocl

    if not args.no_opencl and ocl.opencl_devices():
        be = ocl.default_opencl()
        cpu = f
        bezcore.render(scene, 64, 48, ground=True, mesh=mesh, backend=be)  # builds the programs
        f = best_frame(scene, mesh, w, h, 0, args.repeat, backend=be)
        passes = {k: v for k, v in f.stats["ms"].items() if k != "tessellate"}
        rows.append({"threads": "opencl", "device": f"{be.device.name} ({be.device.platform.name})", "ms": passes,
                     "passes_ms": sum(passes.values()), "total_ms": f.stats["total_ms"],
                     "rgb_identical_to_cpu": bool(np.array_equal(f.rgb, cpu.rgb))})
        print("opencl: " + ", ".join(f"{k} {v:.1f}" for k, v in passes.items())
              + f"; passes {rows[-1]['passes_ms']:.1f} ms, call {f.stats['total_ms']:.1f} ms; "
              f"rgb identical to the CPU's: {rows[-1]['rgb_identical_to_cpu']}")
    r2 = {"skipped": None}
    big = bezcore.tessellate(scene, level=128)
    cam = bezcore.Camera.frame(scene, aspect=w / h)
    r2["triangles"] = int(len(big.triangles))
    r2["bezcore"] = [bezcore_r2(big, cam, w, h, t, args.repeat) for t in (1, 2)]
    try:
        r2["llvmpipe"] = llvmpipe_r2(big, cam, w, h, args.repeat)
    except Exception as exc:  # moderngl missing or no EGL: say so, keep the rest
        r2["skipped"] = f"llvmpipe comparison skipped: {exc}"
    for row in r2["bezcore"]:
        line = f"R2 bezcore {row['threads']} thread(s): gbuffer {row['gbuffer_ms']:.1f} ms, +lighting {row['gbuffer_lighting_ms']:.1f} ms"
        if "llvmpipe" in r2:
            lp = r2["llvmpipe"]
            row["speedup_gbuffer"] = lp["gbuffer_ms"] / row["gbuffer_ms"]
            row["speedup_gbuffer_lighting"] = lp["gbuffer_lighting_ms"] / row["gbuffer_lighting_ms"]
            line += f" (llvmpipe / bezcore: {row['speedup_gbuffer']:.2f}x, {row['speedup_gbuffer_lighting']:.2f}x)"
        print(line)
    if "llvmpipe" in r2:
        print(f"R2 llvmpipe ({r2['llvmpipe']['renderer']}): gbuffer {r2['llvmpipe']['gbuffer_ms']:.1f} ms, "
              f"+lighting {r2['llvmpipe']['gbuffer_lighting_ms']:.1f} ms")
    else:
        print(r2["skipped"])
    out = Path(args.images)
    out.mkdir(parents=True, exist_ok=True)
    for view in bezcore.rendering.VIEWS:
        bezcore.render(scene, 480, 270, ground=True, mesh=mesh, view=view).save(out / f"render_{view}.png")
    bezcore.render(scene, 480, 270, ground=True, mesh=mesh, anaglyph=True).save(out / "render_anaglyph.png")
    result = {"machine": platform.processor() or platform.machine(), "cpus": os.cpu_count(),
              "bezcore": bezcore.__version__, "size": [w, h], "triangles": int(len(mesh.triangles)) + 2,
              "tessellate_ms": tess_ms, "repeat": args.repeat, "rows": rows, "r2": r2,
              "info": {k: v for k, v in bezcore.info().items() if k in ("simd", "threads")}}
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(result, indent=2))
    print(f"wrote {args.json} and the view images in {out}")


if __name__ == "__main__":
    main()
