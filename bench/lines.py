"""Silhouettes and creases: quality, frame coherence and cost.

* quality: on a raw marching-cubes sphere (radius 14 voxels), over 30 views,
  the pieces per view, how many are closed, and the drawn length against
  the analytic tangent circle, for the edges between front- and back-facing
  triangles ("faces") and the interpolated contour on raw and on smoothed
  normals (the default);
* coherence: under 1 degree of rotation, the share of line pixels found
  again (within 1 px) where their surface point moved (the dot-persistence
  method applied to lines), from GL renders;
* cost: frame time of the Thorax row of Table 1 (stippled, 512 x 512) with
  and without silhouettes and creases, and the CPU extraction per frame;
  precompute time against mesh size, up to a 1.3M-face sphere.

    python -m bench.lines --out bench/results
"""

import argparse
import json
import math
import platform
import time
from pathlib import Path

import numpy as np


def cpu_model():
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def mc_sphere(radius=14.0, size=40):
    from pystipple.geometry.mesh import Mesh
    from pystipple.surfaces.extraction import extract_surface
    from pystipple.volumes.volume import Volume

    c = (size - 1) / 2
    g = np.stack(np.meshgrid(*[np.arange(size)] * 3, indexing="ij"), axis=-1)
    mask = (np.linalg.norm(g - c, axis=-1) < radius).astype(np.int16)
    m = extract_surface(Volume(mask), labels=[1])
    return Mesh(m.vertices - c, m.faces, m.normals, name="mc sphere")


def face_silhouette(features, eye):
    """Mesh edges between front- and back-facing triangles (the object-space alternative)."""
    from pystipple.geometry.feature_lines import LevelSet, face_normals

    e = features.edges
    fn, _ = face_normals(features.vertices, features.faces)
    centre = features.vertices[features.faces].mean(axis=1)
    front = np.einsum("ij,ij->i", fn, centre - eye) < 0
    two = e.face_count == 2
    ids = np.flatnonzero(two & (front[e.faces[:, 0]] != front[np.maximum(e.faces[:, 1], 0)]))
    used, inverse = np.unique(e.vertices[ids], return_inverse=True)
    return LevelSet(features.vertices[used], inverse.reshape(-1, 2), used)


def view_eye(step, distance):
    a, e = math.radians(3.0 * step), math.radians(10.0 + 2.0 * step)
    return distance * np.array([math.sin(a) * math.cos(e), math.sin(e), math.cos(a) * math.cos(e)])


def quality():
    from pystipple.geometry.feature_lines import FeatureGeometry, curves

    mesh = mc_sphere()
    radius, distance = 14.0, 60.0
    circle = 2 * math.pi * radius * math.sqrt(1 - (radius / distance) ** 2)
    methods = {"faces": (FeatureGeometry(mesh), face_silhouette),
               "interpolated, raw normals": (FeatureGeometry(mesh, normal_smoothing=0), None),
               "interpolated, smoothed normals (default)": (FeatureGeometry(mesh), None)}
    out = {"mesh_faces": mesh.face_count}
    for name, (features, custom) in methods.items():
        pieces, closed, ratio, ms = [], [], [], []
        for step in range(30):
            eye = view_eye(step, distance)
            start = time.perf_counter()
            found = custom(features, eye) if custom else features.contours(eye=eye)
            ms.append(1000 * (time.perf_counter() - start))
            p, c = curves(found)
            seg = found.lines()
            pieces.append(p)
            closed.append(c)
            ratio.append(float(np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1).sum() / circle))
        out[name] = {"pieces_mean": float(np.mean(pieces)), "pieces_max": int(max(pieces)),
                     "closed_mean": float(np.mean(closed)),
                     "length_over_circle": float(np.mean(ratio)),
                     "cpu_ms_median": float(np.median(ms))}
    return out


def _dark(image):
    return image[..., :3].astype(int).sum(axis=2) < 200


def coherence(size=256, frames=12):
    """Share of line pixels of frame k found again in frame k+1 where their point moved."""
    import trimesh

    from pystipple.geometry.mesh_files import from_trimesh
    from pystipple.render.actor import Actor
    from pystipple.render.mapper import StippleMapper
    from pystipple.render.lines import line_bias
    from pystipple.render.renderer import Renderer
    from pystipple.render.gl.window import OffscreenWindow
    from pystipple.render.lighting import Material
    from pystipple.render.lines import Lines, frame_segments, project
    from pystipple.render.property import Property

    flat = Material(ambient=1.0, diffuse=0.0)
    box = from_trimesh(trimesh.creation.box(extents=(20.0, 14.0, 10.0)))
    cases = {"silhouette (mc sphere)": (mc_sphere(), Lines(width=1.5), "silhouette", None),
             "silhouette, faces (mc sphere)": (mc_sphere(), Lines(width=1.5), "silhouette",
                                               face_silhouette),
             "crease (box)": (box, Lines(silhouette=False, crease_angle=60.0, width=1.5),
                              "crease", None)}
    out = {}
    with OffscreenWindow(size, size) as window:
        for name, (mesh, lines, kind, custom) in cases.items():
            r = Renderer()
            actor = r.add_actor(Actor(StippleMapper(mesh, cache_features=False),
                                      Property(style="shade", material=flat, lines=lines)))
            features = actor.mapper.features()
            if custom is not None:  # draw the face-based silhouette through the same pass
                features.contours = lambda eye=None, direction=None, f=features: custom(f, eye)
            r.camera.position = np.array([0.3, 0.4, 1.0])
            r.reset_camera()
            r.camera.elevation(15.0)
            found, exact, total = 0, 0, 0
            previous = None
            for _ in range(frames):
                image = window.render(r)
                mask = _dark(image)
                cam = r.camera
                segs = frame_segments(features, lines, cam, actor.mapper.anchor, size)[kind]
                t = np.linspace(0.0, 1.0, 5)[None, :, None]
                points = (segs[:, :1] + t * (segs[:, 1:] - segs[:, :1])).reshape(-1, 3)
                matrices = (cam.view_matrix() @ actor.model_matrix(), cam.projection_matrix(1.0),
                            line_bias(actor, cam, size, kind), cam.orthographic, size, size,
                            cam.near)
                if previous is not None:
                    old_points = previous
                    xy, _ = project(old_points, *matrices)
                    ix = np.clip(np.rint(xy).astype(int), 1, size - 2)
                    near = np.zeros(len(ix), dtype=bool)
                    for dy in (-1, 0, 1):
                        for dx in (-1, 0, 1):
                            near |= mask[ix[:, 1] + dy, ix[:, 0] + dx]
                    found += int(near.sum())
                    exact += int(mask[ix[:, 1], ix[:, 0]].sum())
                    total += len(near)
                # Keep the points that are drawn (visible) this frame for the next one.
                xy, _ = project(points, *matrices)
                ix = np.clip(np.rint(xy).astype(int), 0, size - 1)
                previous = points[mask[ix[:, 1], ix[:, 0]]]
                r.camera.azimuth(1.0)
            out[name] = {"found_again_within_1px": found / max(total, 1),
                         "found_again_same_pixel": exact / max(total, 1), "points": total}
    return out


def frame_cost(mesh, size=512, frames=20, warmup=3):
    from pystipple.render.actor import Actor
    from pystipple.render.mapper import StippleMapper
    from pystipple.render.renderer import Renderer
    from pystipple.render.gl.window import OffscreenWindow
    from pystipple.render.lines import Lines, frame_segments
    from pystipple.render.property import Property

    both = Lines(crease_angle=60.0, width=1.5)
    settings = {"no lines": None, "silhouette + crease 60": both,
                "silhouette + crease 60, no overlap": both}
    out = {}
    with OffscreenWindow(size, size) as window:
        from OpenGL import GL  # after the window: pystipple binds the platform first

        renderers = {}
        for name, lines in settings.items():
            r = Renderer()
            r.add_actor(Actor(StippleMapper(mesh, cache_features=False),
                              Property(style="stipple", lines=lines)))
            r.reset_camera()
            renderers[name] = r
        start = time.perf_counter()
        features = renderers["silhouette + crease 60"].actors[0].mapper.features()
        features.creases(60.0)
        out["precompute_s"] = time.perf_counter() - start
        times = {name: [] for name in settings}
        cpu = []
        for index in range(warmup + frames):  # interleaved, so load changes hit both alike
            for name, r in renderers.items():
                r.camera.azimuth(2.0)
                # no overlap: the segments are worked out in the drawing thread
                r.overlap_lines = not name.endswith("no overlap")
                t0 = time.perf_counter()
                window.render(r, read=False)
                GL.glFinish()
                if index >= warmup:
                    times[name].append(time.perf_counter() - t0)
            if index >= warmup:
                r = renderers["silhouette + crease 60"]
                a = r.actors[0]
                t0 = time.perf_counter()
                frame_segments(features, a.property.lines, r.camera, a.mapper.anchor, size)
                cpu.append(time.perf_counter() - t0)
        for name, values in times.items():
            out[name + " ms"] = 1000 * float(np.median(values))
        out["extraction ms"] = 1000 * float(np.median(cpu))
        out["added"] = out["silhouette + crease 60 ms"] / out["no lines ms"] - 1.0
        out["added, no overlap"] = (out["silhouette + crease 60, no overlap ms"]
                                    / out["no lines ms"] - 1.0)
    return out


def precompute_table(subdivisions=(5, 6, 7, 8)):
    import trimesh

    from pystipple.geometry.feature_lines import FeatureGeometry
    from pystipple.geometry.mesh_files import from_trimesh

    rows = []
    for level in subdivisions:
        mesh = from_trimesh(trimesh.creation.icosphere(level))
        t0 = time.perf_counter()
        features = FeatureGeometry(mesh)
        t1 = time.perf_counter()
        features.culling
        features.creases(60.0)
        t2 = time.perf_counter()
        features.tensors
        t3 = time.perf_counter()
        eye = np.array([0.3, 0.2, 5.0])
        contour = [time.perf_counter()]
        for _ in range(3):
            features.contours(eye=eye)
            contour.append(time.perf_counter())
        features.suggestive(eye=eye)
        t4 = time.perf_counter()
        rows.append({"faces": mesh.face_count, "edges_normals_s": t1 - t0,
                     "culling_creases_s": t2 - t1, "curvature_s": t3 - t2,
                     "contour_per_frame_ms": 1000 * float(np.median(np.diff(contour))),
                     "suggestive_per_frame_ms": 1000 * (t4 - contour[-1])})
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(prog="bench.lines", description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="bench/results")
    p.add_argument("--mesh-cache", help="folder of the Table 1 row meshes (default OUT/meshes)")
    p.add_argument("--skip", nargs="*", default=[], choices=("quality", "coherence", "cost",
                                                             "precompute"))
    args = p.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    result = {"cpu": cpu_model()}
    if "quality" not in args.skip:
        result["quality"] = quality()
        print(json.dumps(result["quality"], indent=1))
    if "coherence" not in args.skip:
        result["coherence"] = coherence()
        print(json.dumps(result["coherence"], indent=1))
    if "cost" not in args.skip:
        from .meshes import TABLE1, SceneMeshes

        row = next(r for r in TABLE1 if r.model == "Thorax")
        mesh, info = SceneMeshes(cache=args.mesh_cache or out / "meshes").row_mesh(row)
        result["cost"] = {"row": row.model, "faces": mesh.face_count, "source": info["source"],
                          **frame_cost(mesh)}
        print(json.dumps(result["cost"], indent=1))
    if "precompute" not in args.skip:
        result["precompute"] = precompute_table()
        print(json.dumps(result["precompute"], indent=1))
    (out / "lines.json").write_text(json.dumps(result, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
