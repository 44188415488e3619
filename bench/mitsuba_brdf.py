#!/usr/bin/env python3
"""Benchmark (not a test): fused BSDF eval+pdf throughput of Specula against Mitsuba 3
`llvm_ad_rgb`, measured back to back in one run on this machine, with the ratio per model.

Inputs, the same kind on both sides: N (default 1M) direction pairs, wo and wi uniform on the
sphere (Mitsuba: its own PCG32; Specula: `specula bench brdf`'s PCG64, fixed seed). For the
reflection models wi is mirrored to wo's side; Specula's models are two-sided and mirror a
lower pair up themselves, Mitsuba's are one-sided, so for Mitsuba both directions are mirrored
to the upper hemisphere (the same work per pair on both sides). Conventions: Specula's wo
(toward the viewer) is Mitsuba's `si.wi`, Specula's wi is Mitsuba's `wo`.

Mitsuba figure: best of 5 timed `bsdf.eval_pdf(ctx, si, wo)` + `dr.eval` + `dr.sync_thread`
after 2 warm-up calls (the kernel is compiled once and then served from Dr.Jit's cache), on
all threads (Dr.Jit's pool) and, with --single, on one thread (`dr.set_thread_count(1)`).
Specula figure: `specula bench brdf --json` (scalar, batch one thread, batch all threads).

Models compared (Specula bench name -> Mitsuba plugin):
  diffuse             -> diffuse 0.8
  conductor_ggx       -> roughconductor ggx alpha 0.3 material Au (sample_visible)
  conductor_beckmann  -> roughconductor beckmann alpha 0.3 material Au
  dielectric_ggx      -> roughdielectric ggx alpha 0.3 int_ior 1.5 ext_ior 1.0
  dielectric_beckmann -> roughdielectric beckmann alpha 0.3 int_ior 1.5
  plastic_ggx         -> roughplastic ggx alpha 0.3 diffuse 0.5 int_ior 1.5 (nonlinear false)

Mitsuba's Beckmann masking is Walter et al.'s rational G1 (2007, eq. 27) taken separably,
G1(wo) G1(wi); Specula's default is the exact Smith Λ, height-correlated. The rows
*_beckmann_walter compare Specula with `"lambda": "walter"` (Walter's Λ, still
height-correlated: the cost of one rational Λ per direction, as Mitsuba's) against the same
Mitsuba figures as the exact rows above them.

Usage:
    pip install mitsuba                      # Dr.Jit's LLVM backend needs libLLVM >= 15
    apt-get install libllvm19                # LLVM 19 is known to work here
    export DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1
    python3 bench/mitsuba_brdf.py --specula target/release/specula [--pairs 1000000] [--json]
"""

import argparse
import json
import math
import os
import subprocess
import sys
import time

MODELS = {
    "diffuse": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.8, 0.8, 0.8]}},
    "conductor_ggx": {
        "type": "roughconductor",
        "distribution": "ggx",
        "alpha": 0.3,
        "material": "Au",
    },
    "conductor_beckmann": {
        "type": "roughconductor",
        "distribution": "beckmann",
        "alpha": 0.3,
        "material": "Au",
    },
    "dielectric_ggx": {
        "type": "roughdielectric",
        "distribution": "ggx",
        "alpha": 0.3,
        "int_ior": 1.5,
        "ext_ior": 1.0,
    },
    "dielectric_beckmann": {
        "type": "roughdielectric",
        "distribution": "beckmann",
        "alpha": 0.3,
        "int_ior": 1.5,
        "ext_ior": 1.0,
    },
    "plastic_ggx": {
        "type": "roughplastic",
        "distribution": "ggx",
        "alpha": 0.3,
        "int_ior": 1.5,
        "diffuse_reflectance": {"type": "rgb", "value": [0.5, 0.5, 0.5]},
    },
}

# Specula rows measured against the Mitsuba figures of another row (see the module doc).
WALTER_ROWS = {
    "conductor_beckmann_walter": "conductor_beckmann",
    "dielectric_beckmann_walter": "dielectric_beckmann",
}


def mitsuba_rates(pairs, single):
    """Mevals/s of Mitsuba's eval_pdf per model: {name: {"nt": .., "1t": ..}}."""
    import drjit as dr
    import mitsuba as mi

    mi.set_variant("llvm_ad_rgb")
    rng = mi.PCG32(size=pairs, initstate=7)

    def sphere():
        z = 1.0 - 2.0 * rng.next_float32()
        s = dr.safe_sqrt(1.0 - z * z)
        phi = 2.0 * math.pi * rng.next_float32()
        return mi.Vector3f(s * dr.cos(phi), s * dr.sin(phi), z)

    wo = sphere()
    wi = sphere()
    wi_refl = mi.Vector3f(wi.x, wi.y, dr.select(wi.z * wo.z < 0, -wi.z, wi.z))
    # One-sided Mitsuba models: mirror each reflection pair to the upper hemisphere.
    up = wo.z < 0
    wo_up = mi.Vector3f(wo.x, wo.y, dr.abs(wo.z))
    wi_up = mi.Vector3f(wi_refl.x, wi_refl.y, dr.select(up, -wi_refl.z, wi_refl.z))
    dr.eval(wo, wi, wo_up, wi_up)
    ctx = mi.BSDFContext()

    def run(bsdf, o, i):
        si = dr.zeros(mi.SurfaceInteraction3f, pairs)
        si.wi = o
        si.sh_frame = mi.Frame3f(mi.Vector3f(0, 0, 1))
        f, pdf = bsdf.eval_pdf(ctx, si, i)
        dr.eval(f, pdf)
        dr.sync_thread()

    def best(bsdf, o, i):
        for _ in range(2):
            run(bsdf, o, i)
        t_best = math.inf
        for _ in range(5):
            t = time.perf_counter()
            run(bsdf, o, i)
            t_best = min(t_best, time.perf_counter() - t)
        return pairs / t_best / 1e6

    out = {}
    default_threads = dr.thread_count()
    for name, desc in MODELS.items():
        bsdf = mi.load_dict(desc)
        o, i = (wo, wi) if name.startswith("dielectric") else (wo_up, wi_up)
        dr.set_thread_count(default_threads)
        rates = {"nt": best(bsdf, o, i)}
        if single:
            dr.set_thread_count(1)
            rates["1t"] = best(bsdf, o, i)
            dr.set_thread_count(default_threads)
        out[name] = rates
    return out, default_threads, mi.__version__


def specula_rates(exe, pairs):
    res = subprocess.run(
        [exe, "bench", "brdf", "--json", "--pairs", str(pairs)],
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(res.stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--specula", default="target/release/specula")
    ap.add_argument("--pairs", type=int, default=1_000_000)
    ap.add_argument("--single", action="store_true", help="also Mitsuba on one thread")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    try:
        import mitsuba  # noqa: F401
    except ImportError:
        print("mitsuba is not importable (pip install mitsuba): nothing to compare", file=sys.stderr)
        return 2
    stamp = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    mit, mit_threads, mit_version = mitsuba_rates(args.pairs, args.single)
    spec = specula_rates(args.specula, args.pairs)
    def row(name, s, m):
        r = {
            "model": name,
            "mitsuba_nt": round(m["nt"], 2),
            "specula_scalar": s["scalar"],
            "specula_batch_1t": s["batch_1t"],
            "specula_batch_nt": s["batch_nt"],
            "ratio_nt": round(s["batch_nt"] / m["nt"], 3),
        }
        if "1t" in m:
            r["mitsuba_1t"] = round(m["1t"], 2)
            r["ratio_1t"] = round(s["batch_1t"] / m["1t"], 3)
        return r

    rows = [row(name, spec["models"][name], m) for name, m in mit.items()]
    rows += [
        row(name, spec["models"][name], mit[base])
        for name, base in WALTER_ROWS.items()
        if base in mit and name in spec["models"]
    ]
    meta = {
        "date": stamp,
        "pairs": args.pairs,
        "mitsuba": f"{mit_version} llvm_ad_rgb, {mit_threads} threads",
        "specula": f"{spec['threads']} threads, SIMD {spec['simd']}",
        "load_average": os.getloadavg(),
    }
    if args.json:
        print(json.dumps({"meta": meta, "rows": rows}))
        return 0
    print(f"# {stamp}, {args.pairs} pairs; Mitsuba {meta['mitsuba']}; Specula {meta['specula']}")
    print(f"# load average {meta['load_average'][0]:.2f} (the two ran back to back)")
    hdr = "| model | Mitsuba eval_pdf | Specula scalar | batch 1 thr | batch all thr | ratio (all thr) |"
    if args.single:
        hdr += " Mitsuba 1 thr | ratio (1 thr) |"
    print(hdr)
    print("|" + "---|" * (hdr.count("|") - 1))
    for r in rows:
        line = (
            f"| {r['model']} | {r['mitsuba_nt']} | {r['specula_scalar']} | "
            f"{r['specula_batch_1t']} | {r['specula_batch_nt']} | {r['ratio_nt']}× |"
        )
        if args.single:
            line += f" {r['mitsuba_1t']} | {r['ratio_1t']}× |"
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
