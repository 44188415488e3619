#!/usr/bin/env python3
"""Benchmark (not a test): Specula's GPU path tracer against Mitsuba 3 `llvm_ad_rgb` on the
bundled showcase scene (assets/showcase.gltf).

The Mitsuba scene is built with `mi.load_dict` from the numbers in
crates/scene/examples/make_default_scene.rs (the generator of showcase.gltf):

- five spheres, radius 0.5, centres (-2.4 + 1.2 i, 0.5, 0), i = 0..4, as native `sphere`s
  (Specula renders 48x24 UV-sphere meshes with interpolated normals);
- ground: the [-1, 1]^2 XZ quad scaled 20x, facing +Y, diffuse 0.5;
- area light: the same quad scaled 0.6, turned 180 deg about X (facing -Y), at (0, 3.2, 0.8),
  one-sided, radiance 10 * (1, 0.95, 0.9), black diffuse BSDF;
- camera at (0, 1.8, 7.5) looking at (0, 0.5, 0), yfov 0.7 rad, aspect 1.5 (360x240);
- environment assets/sky.hdr, rotated so Mitsuba's equirect convention matches Specula's
  (see ENV_ROTATE_Y below);
- materials from each sphere's `extras.brdf`: diffuse -> `diffuse`; oren_nayar (sigma 0.5) ->
  `diffuse` (Mitsuba 3 has no Oren-Nayar BSDF); conductor Au GGX alpha 0.09 ->
  `roughconductor` "Au" ggx 0.09; dielectric IOR 1.5 alpha 0 -> `dielectric` 1.5 / 1.0;
  plastic IOR 1.5 alpha 0.09 reflectance (0.1, 0.3, 0.8) -> `roughplastic` ggx 0.09.
- integrator `path`, max_depth 8 (Mitsuba and Specula both count path segments), box filter.

Usage (with mitsuba installed in a venv outside the repo):

    python3 -m venv /tmp/mitsuba-venv && /tmp/mitsuba-venv/bin/pip install mitsuba numpy
    # Dr.Jit's LLVM backend needs libLLVM >= 15, and with Debian's LLVM 15 the path
    # integrator's kernel aborts ("Cannot select: fminimum"); LLVM 19 works, unpacked without
    # installing: (cd /tmp/llvm19 && apt-get download libllvm19 && dpkg-deb -x libllvm19_*.deb root)
    export DRJIT_LIBLLVM_PATH=/tmp/llvm19/root/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1
    /tmp/mitsuba-venv/bin/python bench/mitsuba_showcase.py render --spp 4 --out /tmp/m.exr
    /tmp/mitsuba-venv/bin/python bench/mitsuba_showcase.py bench \
        --specula target/release/specula --workdir /tmp/mb

`bench` measures, on this machine: Msamples/s of both renderers at 16 spp, and the
equal-time luminance RMSE of each against its own high-spp reference (different seeds), at
T = Specula's wall time for 16 spp, Mitsuba given the spp that fits in T. Existing Specula
EXRs can be reused with --specula-ref / --specula-test / --specula-test-seconds.
"""

import argparse
import json
import math
import os
import re
import subprocess
import sys
import time

import numpy as np
import mitsuba as mi

mi.set_variant("llvm_ad_rgb")

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WIDTH, HEIGHT = 360, 240
MAX_DEPTH = 8
# Specula's equirect map: u = 0.5 (image centre) looks toward -Z, u = 0.75 toward +X, +Y up
# (crates/scene/src/environment.rs `uv_to_dir`). Mitsuba's envmap puts u = 0 at -Z and
# u = 0.25 at +X, +Y up: the same map turned by 180 deg about Y.
ENV_ROTATE_Y = 180.0
# Mitsuba's sampler plugin (independent, stratified, multijitter, orthogonal, ldsampler); the
# comparison script sets it from --mitsuba-sampler.
SAMPLER = "independent"
LUM = np.array([0.2126, 0.7152, 0.0722])

T = mi.ScalarTransform4f


def scene_dict(width=WIDTH, height=HEIGHT, spp=16, seed=0):
    def sphere(i, bsdf):
        return {"type": "sphere", "center": [-2.4 + 1.2 * i, 0.5, 0.0], "radius": 0.5, "bsdf": bsdf}

    return {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": MAX_DEPTH},
        "sensor": {
            "type": "perspective",
            "fov_axis": "y",
            "fov": math.degrees(0.7),
            "near_clip": 0.01,
            "to_world": T().look_at(origin=[0, 1.8, 7.5], target=[0, 0.5, 0], up=[0, 1, 0]),
            "sampler": {"type": SAMPLER, "sample_count": spp, "seed": seed},
            "film": {
                "type": "hdrfilm",
                "width": width,
                "height": height,
                "rfilter": {"type": "box"},
                "pixel_format": "rgb",
            },
        },
        "env": {
            "type": "envmap",
            "filename": os.path.join(REPO, "assets", "sky.hdr"),
            "to_world": T().rotate([0, 1, 0], ENV_ROTATE_Y),
        },
        "diffuse": sphere(0, {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.8, 0.25, 0.2]}}),
        # Oren-Nayar sigma 0.5 in Specula; Mitsuba 3 has no Oren-Nayar, so Lambert.
        "oren_nayar": sphere(1, {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.75, 0.6, 0.45]}}),
        "gold": sphere(2, {"type": "roughconductor", "material": "Au", "distribution": "ggx", "alpha": 0.09}),
        "glass": sphere(3, {"type": "dielectric", "int_ior": 1.5, "ext_ior": 1.0}),
        "plastic": sphere(4, {
            "type": "roughplastic",
            "distribution": "ggx",
            "alpha": 0.09,
            "int_ior": 1.5,
            "ext_ior": 1.0,
            "diffuse_reflectance": {"type": "rgb", "value": [0.1, 0.3, 0.8]},
        }),
        "ground": {
            "type": "rectangle",
            # rectangle: [-1, 1]^2 in XY facing +Z -> XZ plane facing +Y, 20x.
            "to_world": T().scale([20, 1, 20]) @ T().rotate([1, 0, 0], -90),
            "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.5, 0.5, 0.5]}},
        },
        "light": {
            "type": "rectangle",
            # facing -Y, 1.2 x 1.2, at (0, 3.2, 0.8)
            "to_world": T().translate([0, 3.2, 0.8]) @ T().scale([0.6, 1, 0.6]) @ T().rotate([1, 0, 0], 90),
            "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.0, 0.0, 0.0]}},
            "emitter": {"type": "area", "radiance": {"type": "rgb", "value": [10.0, 9.5, 9.0]}},
        },
    }


def render_mitsuba(spp, seed=0, width=WIDTH, height=HEIGHT, pass_spp=16, make=scene_dict):
    """Renders `spp` samples per pixel in passes of at most `pass_spp` (Mitsuba keeps one lane
    per sample in flight, so big spp in one pass runs out of memory) and averages them.
    `make(width, height, spp, seed)` builds the scene dict (default: the showcase).
    Returns (image HxWx3 float64, wall seconds of the sampling, excluding scene loading)."""
    scene = mi.load_dict(make(width, height, min(spp, pass_spp), seed))
    acc = np.zeros((height, width, 3))
    done, k = 0, 0
    t0 = time.perf_counter()
    while done < spp:
        n = min(pass_spp, spp - done)
        img = mi.render(scene, spp=n, seed=seed * 100003 + k)
        acc += np.array(img, dtype=np.float64)[..., :3] * n
        done += n
        k += 1
    secs = time.perf_counter() - t0
    return acc / spp, secs


def warm_up(width=WIDTH, height=HEIGHT):
    """First render JIT-compiles the kernels (cached afterwards); keep it out of the timings."""
    render_mitsuba(1, seed=999, width=width, height=height)
    render_mitsuba(16, seed=998, width=width, height=height)


def read_exr(path):
    return np.array(mi.Bitmap(path), dtype=np.float64)[..., :3]


def write_png(path, img):
    mi.util.write_bitmap(path, mi.Bitmap(img.astype(np.float32)))


def lum_rmse(img, ref):
    d = (img - ref) @ LUM
    return float(np.sqrt(np.mean(d * d)))


def noise_corrected(rmse, n, n_ref):
    """RMSE against the true image, removing the reference's own noise (independent renders:
    E[rmse^2] = sigma^2 (1/n + 1/n_ref))."""
    sigma2 = rmse * rmse / (1.0 / n + 1.0 / n_ref)
    return math.sqrt(sigma2 / n)


def run_specula(binary, spp, seed, out, width=WIDTH, height=HEIGHT):
    cmd = [binary, "render", "--spp", str(spp), "--seed", str(seed), "--width", str(width),
           "--height", str(height), "--max-depth", str(MAX_DEPTH), "--out", out]
    print("$", " ".join(cmd), flush=True)
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, check=True)
    wall = time.perf_counter() - t0
    print(r.stdout.strip(), flush=True)
    # "360x240, 16 spp, 16.59 s (first sample after 2.1 s), ...": the sampling time Specula
    # itself reports.
    secs = None
    for line in r.stdout.splitlines():
        m = re.search(r"spp, ([0-9.]+) s\b", line)
        if m:
            secs = float(m.group(1))
    return secs if secs is not None else wall


def cmd_render(a):
    warm_up(a.width, a.height)
    img, secs = render_mitsuba(a.spp, a.seed, a.width, a.height)
    mi.Bitmap(img.astype(np.float32)).write(a.out)
    ms = a.width * a.height * a.spp / secs / 1e6
    print(f"mitsuba {mi.__version__} {mi.variant()}: {a.width}x{a.height}, {a.spp} spp, "
          f"{secs:.2f} s, {ms:.3f} Msamples/s -> {a.out}")


def cmd_bench(a):
    os.makedirs(a.workdir, exist_ok=True)
    w, h = a.width, a.height
    res = {"width": w, "height": h, "max_depth": MAX_DEPTH, "mitsuba": mi.__version__}

    # Specula: 16 spp throughput run (also its equal-time image) and its reference.
    if a.specula_test:
        s_test, s_secs = read_exr(a.specula_test), a.specula_test_seconds
    else:
        p = os.path.join(a.workdir, "specula_16.exr")
        s_secs = run_specula(a.specula, 16, 0, p, w, h)
        s_test = read_exr(p)
    if a.specula_ref:
        s_ref = read_exr(a.specula_ref)
    else:
        p = os.path.join(a.workdir, f"specula_ref{a.specula_ref_spp}.exr")
        run_specula(a.specula, a.specula_ref_spp, 7, p, w, h)
        s_ref = read_exr(p)
    res["specula_16spp_s"] = s_secs
    res["specula_msamples_s"] = w * h * 16 / s_secs / 1e6

    # Mitsuba: warm-up, 16 spp throughput, equal-time render, reference.
    warm_up(w, h)
    m16, m16_secs = render_mitsuba(16, 0, w, h)
    res["mitsuba_16spp_s"] = m16_secs
    res["mitsuba_msamples_s"] = w * h * 16 / m16_secs / 1e6
    m_spp = max(16, int(s_secs / m16_secs * 16) // 16 * 16)
    m_test, m_test_secs = render_mitsuba(m_spp, 1, w, h)
    res["mitsuba_equal_time_spp"] = m_spp
    res["mitsuba_equal_time_s"] = m_test_secs
    m_ref_spp = max(a.mitsuba_ref_spp, 4 * m_spp)
    m_ref, m_ref_secs = render_mitsuba(m_ref_spp, 2, w, h)
    res["mitsuba_ref_spp"] = m_ref_spp
    res["mitsuba_ref_s"] = m_ref_secs
    mi.Bitmap(m_ref.astype(np.float32)).write(os.path.join(a.workdir, f"mitsuba_ref{m_ref_spp}.exr"))
    mi.Bitmap(m_test.astype(np.float32)).write(os.path.join(a.workdir, f"mitsuba_{m_spp}.exr"))

    # Errors: luminance RMSE of each renderer against its own reference.
    s_rmse = lum_rmse(s_test, s_ref)
    m_rmse = lum_rmse(m_test, m_ref)
    s_ref_spp = a.specula_ref_spp
    res["specula_rmse_raw"] = s_rmse
    res["mitsuba_rmse_raw"] = m_rmse
    res["specula_rmse"] = noise_corrected(s_rmse, 16, s_ref_spp)
    # Mitsuba's equal-time error, scaled to exactly T (error ~ 1/sqrt(time)).
    m_corr = noise_corrected(m_rmse, m_spp, m_ref_spp)
    res["mitsuba_rmse"] = m_corr
    res["mitsuba_rmse_at_T"] = m_corr * math.sqrt(m_test_secs / s_secs)
    res["rmse_ratio_specula_over_mitsuba"] = res["specula_rmse"] / res["mitsuba_rmse_at_T"]
    res["mean_lum_specula_ref"] = float(np.mean(s_ref @ LUM))
    res["mean_lum_mitsuba_ref"] = float(np.mean(m_ref @ LUM))
    for name, img in [("specula_ref", s_ref), ("mitsuba_ref", m_ref)]:
        write_png(os.path.join(a.workdir, name + ".png"), img)
    print(json.dumps(res, indent=2))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("render", help="render the showcase with Mitsuba")
    r.add_argument("--spp", type=int, default=16)
    r.add_argument("--seed", type=int, default=0)
    r.add_argument("--width", type=int, default=WIDTH)
    r.add_argument("--height", type=int, default=HEIGHT)
    r.add_argument("--out", default="mitsuba.exr")
    b = sub.add_parser("bench", help="throughput and equal-time RMSE, both renderers")
    b.add_argument("--specula", default=os.path.join(REPO, "target", "release", "specula"))
    b.add_argument("--workdir", default="/tmp/mitsuba-showcase")
    b.add_argument("--width", type=int, default=WIDTH)
    b.add_argument("--height", type=int, default=HEIGHT)
    b.add_argument("--specula-ref-spp", type=int, default=256)
    b.add_argument("--mitsuba-ref-spp", type=int, default=2048)
    b.add_argument("--specula-ref", help="reuse this Specula reference EXR (--specula-ref-spp spp)")
    b.add_argument("--specula-test", help="reuse this Specula 16 spp EXR ...")
    b.add_argument("--specula-test-seconds", type=float, help="... and its sampling seconds")
    a = ap.parse_args()
    {"render": cmd_render, "bench": cmd_bench}[a.cmd](a)


if __name__ == "__main__":
    sys.exit(main())
