#!/usr/bin/env python3
"""Benchmark (not a test): Specula's GPU path tracer against Mitsuba 3 `llvm_ad_rgb` on both
bundled comparison scenes, from one run: the showcase (assets/showcase.gltf, Mitsuba scene
from bench/mitsuba_showcase.py) and the Cornell box (assets/cornell.gltf, whose triangles --
all in world space -- are read from the glTF buffer and handed to Mitsuba as PLY meshes, so
both renderers see the very same geometry).

Per scene and renderer it prints Msamples/s (the median of --rounds interleaved timing
renders of about 1-3 s each; the rate of the longest error level in brackets), the error per
sample (luminance sigma: RMSE x sqrt(spp) against the renderer's own high-spp reference,
noise-corrected for the reference's own variance), the equal-time RMSE ratio Specula /
Mitsuba and the efficiency ratio 1 / (MSE x seconds), Specula's over Mitsuba's, and it writes an RMSE-against-time chart
(docs/render-rmse-time.svg) and the figures as JSON. The driver Specula ran on is named
(Specula's summary line).

The sigma model assumes RMSE ∝ 1/sqrt(spp), which a low-discrepancy sampler beats, so the
script also prints each renderer's RMSE at one time T (Specula's time for its last level, at its
median rate), read off the log-log line through the renderer's measured levels, and the
efficiency ratio there. Specula always uses its Owen-scrambled Sobol points, so each scene is
compared with Mitsuba under each of --mitsuba-samplers (default: its independent sampler and
its low-discrepancy `ldsampler`, the fair peer; Mitsuba renders in passes of 16 spp, so a
stratified sampler's sets have 16 samples). Each comparison has its own renders and its own
interleaved timing rounds.

    python3 -m venv /tmp/mitsuba-venv && /tmp/mitsuba-venv/bin/pip install mitsuba numpy
    (mkdir -p /tmp/llvm19 && cd /tmp/llvm19 && apt-get download libllvm19 && dpkg-deb -x libllvm19_*.deb root)
    export DRJIT_LIBLLVM_PATH=/tmp/llvm19/root/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1
    /tmp/mitsuba-venv/bin/python bench/mitsuba_compare.py --workdir /tmp/mc

Scene equivalence (Cornell box): diffuse walls; the copper sphere is `roughconductor` GGX
alpha 0.1 with Specula's own RGB (eta, k) of "Cu" (crates/brdf/src/conductor.rs), so both use
the same optical constants; the glass sphere `roughdielectric` GGX alpha 0.1, IOR 1.5/1; the
light a one-sided `area` emitter of radiance (17, 12, 4); camera at (0, 1, 3.9) looking down
-Z, vertical fov 39.3077 deg; `path` integrator, max_depth 8 (segments, as Specula), box
filter. Showcase caveats: see bench/mitsuba_showcase.py and docs/PERFORMANCE-render.md.
"""

import argparse
import json
import math
import os
import re
import struct
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mitsuba_showcase as ms  # noqa: E402  (sets the llvm_ad_rgb variant)

mi = ms.mi
REPO = ms.REPO
LUM = ms.LUM
MAX_DEPTH = 8
CU_ETA = [0.2004377, 0.9240334, 1.102212]
CU_K = [3.9129485, 2.4528477, 2.142188]


def gltf_meshes(path):
    """(name, material extras.brdf, emissive radiance or None, positions, normals, indices)."""
    doc = json.load(open(path))
    base = os.path.dirname(path)
    buf = open(os.path.join(base, doc["buffers"][0]["uri"]), "rb").read()

    def accessor(i):
        a = doc["accessors"][i]
        v = doc["bufferViews"][a["bufferView"]]
        off = v.get("byteOffset", 0) + a.get("byteOffset", 0)
        dt = {5126: np.float32, 5123: np.uint16, 5125: np.uint32}[a["componentType"]]
        n = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[a["type"]]
        return np.frombuffer(buf, dtype=dt, count=a["count"] * n, offset=off).reshape(-1, n)

    out = []
    for mesh in doc["meshes"]:
        prim = mesh["primitives"][0]
        mat = doc["materials"][prim["material"]]
        strength = mat.get("extensions", {}).get("KHR_materials_emissive_strength", {}).get("emissiveStrength", 1.0)
        emissive = mat.get("emissiveFactor")
        radiance = [c * strength for c in emissive] if emissive else None
        out.append((mesh["name"], mat["extras"]["brdf"], radiance,
                    accessor(prim["attributes"]["POSITION"]), accessor(prim["attributes"]["NORMAL"]),
                    accessor(prim["indices"]).reshape(-1, 3).astype(np.int32)))
    return doc, out


def write_ply(path, p, n, f):
    with open(path, "wb") as fh:
        fh.write((f"ply\nformat binary_little_endian 1.0\nelement vertex {len(p)}\n"
                  "property float x\nproperty float y\nproperty float z\n"
                  "property float nx\nproperty float ny\nproperty float nz\n"
                  f"element face {len(f)}\nproperty list uchar int vertex_indices\nend_header\n").encode())
        fh.write(np.hstack([p, n]).astype("<f4").tobytes())
        rows = bytearray()
        for t in f:
            rows += struct.pack("<Biii", 3, int(t[0]), int(t[1]), int(t[2]))
        fh.write(bytes(rows))


def mitsuba_bsdf(b):
    kind = b["bsdf"]
    if kind == "diffuse":
        return {"type": "diffuse", "reflectance": {"type": "rgb", "value": b.get("reflectance", [0.5] * 3)}}
    if kind == "conductor":
        assert b.get("metal") == "Cu", b
        return {"type": "roughconductor", "distribution": "ggx", "alpha": b["alpha"],
                "eta": {"type": "rgb", "value": CU_ETA}, "k": {"type": "rgb", "value": CU_K}}
    if kind == "dielectric":
        return {"type": "roughdielectric", "distribution": "ggx", "alpha": b["alpha"],
                "int_ior": b.get("int_ior", 1.5), "ext_ior": 1.0}
    raise ValueError(kind)


def cornell_dict(workdir, width, height, spp, seed):
    _, meshes = gltf_meshes(os.path.join(REPO, "assets", "cornell.gltf"))
    d = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": MAX_DEPTH},
        "sensor": {
            "type": "perspective", "fov_axis": "y", "fov": 39.3077, "near_clip": 0.01,
            "to_world": ms.T().look_at(origin=[0, 1, 3.9], target=[0, 1, 0], up=[0, 1, 0]),
            "sampler": {"type": ms.SAMPLER, "sample_count": spp, "seed": seed},
            "film": {"type": "hdrfilm", "width": width, "height": height,
                     "rfilter": {"type": "box"}, "pixel_format": "rgb"},
        },
    }
    for i, (name, brdf, radiance, p, n, f) in enumerate(meshes):
        ply = os.path.join(workdir, f"cornell_{i}.ply")
        write_ply(ply, p, n, f)
        shape = {"type": "ply", "filename": ply, "bsdf": mitsuba_bsdf(brdf)}
        if radiance and max(radiance) > 0:
            shape["emitter"] = {"type": "area", "radiance": {"type": "rgb", "value": radiance}}
        d[f"shape_{i}"] = shape
    return d


SCENES = {
    # name: (glTF, width, height, Mitsuba dict builder)
    "showcase": ("assets/showcase.gltf", 240, 160,
                 lambda wd, w, h, spp, seed: ms.scene_dict(w, h, spp, seed)),
    "cornell": ("assets/cornell.gltf", 128, 128, cornell_dict),
}


# Samples per pixel of the timing renders (Specula, Mitsuba): about 1–3 s each on 2 cores.
TIMING_SPP = {"showcase": (64, 512), "cornell": (32, 256)}


def render_mitsuba(builder, workdir, spp, seed, w, h):
    return ms.render_mitsuba(spp, seed, w, h, make=lambda w, h, n, s: builder(workdir, w, h, n, s))


# `specula render --kernel` (mega or wavefront); None leaves the binary's default.
KERNEL = None


def run_specula(binary, gltf, spp, seed, out, w, h):
    cmd = [binary, "render", os.path.join(REPO, gltf), "--spp", str(spp), "--seed", str(seed),
           "--width", str(w), "--height", str(h), "--max-depth", str(MAX_DEPTH), "--out", out]
    if KERNEL:
        cmd += ["--kernel", KERNEL]
    r = subprocess.run(cmd, capture_output=True, text=True, check=True)
    line = r.stdout.strip().splitlines()[-1]
    # "W×H, N spp, S s (first sample after T s), …": S is the sampling time.
    secs = float(re.search(r"spp, ([0-9.]+) s\b", line).group(1))
    driver = line.split("driver ", 1)[1] if "driver " in line else "unknown"
    return secs, driver


def sigma(rmse, n, n_ref):
    """Per-sample luminance sigma from the RMSE of an n-spp image against an n_ref-spp
    reference of the same renderer (independent: E[rmse^2] = sigma^2 (1/n + 1/n_ref))."""
    return math.sqrt(rmse * rmse / (1.0 / n + 1.0 / n_ref))


def rmse_at(points, secs_per_spp, t):
    """Noise-corrected RMSE at time t on the log-log line through the two points (spp,
    rmse_corrected) whose times spp * secs_per_spp bracket t, or the nearest two."""
    pts = sorted((p["spp"] * secs_per_spp, p["rmse_corrected"]) for p in points)
    k = min(max(1, sum(1 for ti, _ in pts if ti < t)), len(pts) - 1)
    (t0, e0), (t1, e1) = pts[k - 1], pts[k]
    slope = math.log(e1 / e0) / math.log(t1 / t0)
    return e0 * math.exp(slope * math.log(t / t0))


def bench_scene(a, name, sampler):
    gltf, w, h, builder = SCENES[name]
    ms.SAMPLER = sampler
    wd = os.path.join(a.workdir, name, sampler)
    os.makedirs(wd, exist_ok=True)
    r = {"scene": name, "mitsuba_sampler": sampler, "width": w, "height": h}
    # Specula: reference, then the levels (each its own render; sampling time as it reports).
    ref_path = os.path.join(wd, "specula_ref.exr")
    r["specula_ref_s"], driver = run_specula(a.specula, gltf, a.specula_ref_spp, 7, ref_path, w, h)
    s_ref = ms.read_exr(ref_path)
    r["driver"] = driver
    s_pts = []
    for n in a.specula_levels:
        p = os.path.join(wd, f"specula_{n}.exr")
        secs, _ = run_specula(a.specula, gltf, n, 0, p, w, h)
        s_pts.append((n, secs, ms.lum_rmse(ms.read_exr(p), s_ref)))
    # Mitsuba: warm-up (JIT), levels, reference.
    render_mitsuba(builder, wd, 16, 999, w, h)
    m_pts = []
    for n in a.mitsuba_levels:
        img, secs = render_mitsuba(builder, wd, n, 1, w, h)
        m_pts.append((n, secs, img))
    m_ref, r["mitsuba_ref_s"] = render_mitsuba(builder, wd, a.mitsuba_ref_spp, 2, w, h)
    m_pts = [(n, s, ms.lum_rmse(img, m_ref)) for n, s, img in m_pts]
    mi.Bitmap(m_ref.astype(np.float32)).write(os.path.join(wd, "mitsuba_ref.exr"))

    def summarise(pts, n_ref):
        n, secs, _ = pts[-1]
        sig = float(np.mean([sigma(e, k, n_ref) for k, _, e in pts]))
        return {"msamples_s": w * h * n / secs / 1e6, "sigma_per_sample": sig,
                "points": [{"spp": k, "seconds": s, "rmse": e,
                            "rmse_corrected": sigma(e, k, n_ref) / math.sqrt(k)} for k, s, e in pts]}

    r["specula"] = summarise(s_pts, a.specula_ref_spp)
    r["mitsuba"] = summarise(m_pts, a.mitsuba_ref_spp)
    # Steady-state rates: `rounds` interleaved renders of each (Specula, Mitsuba, Specula, …),
    # each about a second or more, median Msamples/s. The levels above are short (Specula's
    # 16-spp level lasts a few tenths of a second, part of it in the first, 16 K-path
    # dispatch that measures the rate) and this VM's speed drifts by tens of per cent within
    # minutes, so one timing of each, minutes apart, can skew the ratio either way.
    s_spp, m_spp = TIMING_SPP[name]
    s_rates, m_rates = [], []
    for k in range(a.rounds):
        secs, _ = run_specula(a.specula, gltf, s_spp, 100 + k, os.path.join(wd, "specula_timing.exr"), w, h)
        s_rates.append(w * h * s_spp / secs / 1e6)
        _, secs = render_mitsuba(builder, wd, m_spp, 100 + k, w, h)
        m_rates.append(w * h * m_spp / secs / 1e6)
    for k, rates in (("specula", s_rates), ("mitsuba", m_rates)):
        r[k]["msamples_s_last_level"] = r[k]["msamples_s"]
        r[k]["msamples_s_rounds"] = rates
        r[k]["msamples_s"] = float(np.median(rates))
    # RMSE(T) = sigma / sqrt(T * rate): equal-time ratio and efficiency 1 / (MSE T).
    s, m = r["specula"], r["mitsuba"]
    ratio = (s["sigma_per_sample"] / m["sigma_per_sample"]) * math.sqrt(m["msamples_s"] / s["msamples_s"])
    r["equal_time_rmse_ratio_specula_over_mitsuba"] = ratio
    r["efficiency_ratio_specula_over_mitsuba"] = 1.0 / (ratio * ratio)
    # The sigma model above assumes RMSE ∝ 1/sqrt(spp), which a low-discrepancy sampler beats
    # (Specula's Sobol points always; Mitsuba's with a sampler other than independent),
    # so its ratio depends on which levels it averages. Model-free beside it: each renderer's
    # RMSE at one time T (Specula's 16-spp time at its median rate), from the log-log line
    # through its two levels that bracket T (or the nearest two), the times being spp / rate.
    t_eq = w * h * a.specula_levels[-1] / (s["msamples_s"] * 1e6)
    e_s = rmse_at(s["points"], w * h / (s["msamples_s"] * 1e6), t_eq)
    e_m = rmse_at(m["points"], w * h / (m["msamples_s"] * 1e6), t_eq)
    r["equal_time_seconds"] = t_eq
    r["equal_time_rmse"] = {"specula": e_s, "mitsuba": e_m}
    r["efficiency_ratio_at_equal_time"] = (e_m / e_s) ** 2
    r["mean_lum_specula_ref"] = float(np.mean(s_ref @ LUM))
    r["mean_lum_mitsuba_ref"] = float(np.mean(m_ref @ LUM))
    # Cross-check of the two references (same scene for the Cornell box): per-channel means.
    r["ref_mean_rgb_specula"] = [float(x) for x in s_ref.reshape(-1, 3).mean(0)]
    r["ref_mean_rgb_mitsuba"] = [float(x) for x in m_ref.reshape(-1, 3).mean(0)]
    return r


def chart(results, path):
    """Log-log RMSE (noise-corrected) against seconds, both renderers, both scenes (SVG)."""
    W, H, L, B = 640, 420, 70, 50
    pts = [(p["seconds"], p["rmse_corrected"]) for r in results.values() for k in ("specula", "mitsuba")
           for p in r[k]["points"]]
    xs = [math.log10(max(t, 1e-3)) for t, _ in pts]
    ys = [math.log10(max(e, 1e-6)) for _, e in pts]
    x0, x1, y0, y1 = math.floor(min(xs)), math.ceil(max(xs)), math.floor(min(ys)), math.ceil(max(ys))
    X = lambda t: L + (math.log10(max(t, 1e-3)) - x0) / max(x1 - x0, 1) * (W - L - 20)
    Y = lambda e: H - B - (math.log10(max(e, 1e-6)) - y0) / max(y1 - y0, 1) * (H - B - 30)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
           f'<rect width="{W}" height="{H}" fill="white"/>',
           f'<text x="{W/2}" y="18" text-anchor="middle">luminance RMSE against sampling time (log-log)</text>']
    for d in range(x0, x1 + 1):
        out.append(f'<line x1="{X(10**d)}" y1="30" x2="{X(10**d)}" y2="{H-B}" stroke="#ddd"/>'
                   f'<text x="{X(10**d)}" y="{H-B+16}" text-anchor="middle">{10**d:g} s</text>')
    for d in range(y0, y1 + 1):
        out.append(f'<line x1="{L}" y1="{Y(10**d)}" x2="{W-20}" y2="{Y(10**d)}" stroke="#ddd"/>'
                   f'<text x="{L-6}" y="{Y(10**d)+4}" text-anchor="end">{10**d:g}</text>')
    # Specula's curve once per scene (its renders do not depend on Mitsuba's sampler), then
    # Mitsuba's per sampler.
    palette = ["#1f77b4", "#2ca02c", "#9467bd", "#8c564b", "#e377c2"]
    samplers = list(dict.fromkeys(r["mitsuba_sampler"] for r in results.values()))
    colours = {"specula": "#d62728", **{f"mitsuba {m}": palette[i % len(palette)] for i, m in enumerate(samplers)}}
    dashes = {"showcase": "", "cornell": ' stroke-dasharray="6,4"'}
    ly = 40
    seen = set()
    for r in results.values():
        scene = r["scene"]
        curves = [("mitsuba " + r["mitsuba_sampler"], r["mitsuba"])]
        if scene not in seen:
            seen.add(scene)
            curves.insert(0, ("specula", r["specula"]))
        for k, c in curves:
            p = c["points"]
            d = " ".join(f"{X(q['seconds']):.1f},{Y(q['rmse_corrected']):.1f}" for q in p)
            out.append(f'<polyline points="{d}" fill="none" stroke="{colours[k]}" stroke-width="2"{dashes[scene]}/>')
            out += [f'<circle cx="{X(q["seconds"]):.1f}" cy="{Y(q["rmse_corrected"]):.1f}" r="3" fill="{colours[k]}"/>' for q in p]
            out.append(f'<line x1="{W-250}" y1="{ly}" x2="{W-220}" y2="{ly}" stroke="{colours[k]}" stroke-width="2"{dashes[scene]}/>'
                       f'<text x="{W-215}" y="{ly+4}">{k} {scene}</text>')
            ly += 16
    out.append(f'<text x="{W/2}" y="{H-10}" text-anchor="middle">seconds of sampling ({next(iter(results.values()))["driver"]} vs Mitsuba llvm_ad_rgb)</text>')
    out.append("</svg>")
    with open(path + ".tmp", "w") as fh:
        fh.write("\n".join(out) + "\n")
    os.replace(path + ".tmp", path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--specula", default=os.path.join(REPO, "target", "release", "specula"))
    ap.add_argument("--kernel", choices=["mega", "wavefront"],
                    help="Specula's path-tracer variant (specula render --kernel)")
    ap.add_argument("--mitsuba-samplers", "--mitsuba-sampler", default="independent,ldsampler",
                    help="Mitsuba's samplers, comma-separated (independent, stratified, multijitter, "
                         "orthogonal, ldsampler): one comparison per sampler. Specula always uses its "
                         "Owen-scrambled Sobol points; Mitsuba renders in passes of 16 spp, so a "
                         "stratified sampler's sets have 16 samples")
    ap.add_argument("--workdir", default="/tmp/mitsuba-compare")
    ap.add_argument("--scenes", default="showcase,cornell")
    ap.add_argument("--specula-ref-spp", type=int, default=128)
    ap.add_argument("--specula-levels", default="2,4,8,16")
    ap.add_argument("--mitsuba-ref-spp", type=int, default=2048)
    ap.add_argument("--mitsuba-levels", default="16,64,256")
    ap.add_argument("--rounds", type=int, default=3, help="interleaved timing renders per renderer")
    ap.add_argument("--chart", default=os.path.join(REPO, "docs", "render-rmse-time.svg"))
    a = ap.parse_args()
    global KERNEL
    KERNEL = a.kernel
    samplers = a.mitsuba_samplers.split(",")
    known = {"independent", "stratified", "multijitter", "orthogonal", "ldsampler"}
    if not set(samplers) <= known:
        ap.error(f"--mitsuba-samplers: {a.mitsuba_samplers!r}; allowed: {', '.join(sorted(known))}")
    a.specula_levels = [int(x) for x in a.specula_levels.split(",")]
    a.mitsuba_levels = [int(x) for x in a.mitsuba_levels.split(",")]
    results = {f"{s}/{m}": bench_scene(a, s, m) for s in a.scenes.split(",") for m in samplers}
    print(f"mitsuba {mi.__version__} {mi.variant()} (samplers {', '.join(samplers)}); specula driver {next(iter(results.values()))['driver']}")
    print(f"{'scene/Mitsuba sampler':23} {'renderer':8} {'Msamples/s':>10} {'(level)':>8} {'sigma/sample':>12}  equal-time RMSE ratio S/M  efficiency S/M  RMSE at T  efficiency S/M at T")
    print("T = Specula's time for its last level; RMSE at T from each renderer's measured RMSE-time curve")
    for s, r in results.items():
        for k in ("specula", "mitsuba"):
            tail = (f"  {r['equal_time_rmse_ratio_specula_over_mitsuba']:8.2f}  {r['efficiency_ratio_specula_over_mitsuba']:14.3f}"
                    if k == "specula" else "")
            tail += f"  {r['equal_time_rmse'][k]:.5f}" + (f"  {r['efficiency_ratio_at_equal_time']:.3f}" if k == "specula" else "")
            print(f"{s:23} {k:8} {r[k]['msamples_s']:10.3f} {r[k]['msamples_s_last_level']:8.3f} {r[k]['sigma_per_sample']:12.4f}{tail}")
    with open(os.path.join(a.workdir, "results.json"), "w") as fh:
        json.dump(results, fh, indent=2)
    chart(results, a.chart)
    print(f"wrote {os.path.join(a.workdir, 'results.json')} and {a.chart}")


if __name__ == "__main__":
    sys.exit(main())
