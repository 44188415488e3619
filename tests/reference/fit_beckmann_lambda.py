#!/usr/bin/env python3
"""Generator (not a test) of the piecewise polynomial `BECKMANN_AL` in crates/brdf/src/special.rs:
L(a) = a Λ(a) for Beckmann's exact Smith Λ (Heitz 2014, eq. 80), so that Λ = L(a)/a.

L(a) = (a (erf(a) − 1) + exp(−a²)/√π)/2 is entire, L(0) = 1/(2√π), L'(a) = −erfc(a)/2,
L''(a) = exp(−a²)/√π: it is smooth and bounded where Λ itself has a pole (a → 0, the
horizon), so a polynomial per interval fits it well. On [0, 4) in 16 intervals of width 1/4,
degree 5 in the local t = 4a − i ∈ [0, 1); beyond 4, Λ < 2.3e-10 (below half an ulp of 1 + Λ),
and the kernels take Λ = 0.

What the fit minimises is the error that reaches the renderers, that of 1 + Λ (G1 = 1/(1 + Λ),
G2 = 1/(1 + Λo + Λi)): the error of L weighted by 1/(a + L) (= 1/(a (1 + Λ))), by Chebyshev-node
least squares with Lawson's multiplicative weights (towards minimax). The f32 evaluation (Estrin
in t, then L/a) is checked here against f64 math.erf on 2·10⁶ points: it prints the largest
error of 1 + Λ and the largest relative error of Λ where Λ > 1e-4.

Needs numpy (not a test dependency). Usage: python3 tests/reference/fit_beckmann_lambda.py
"""

import math

import numpy as np

A, N, D = 4.0, 16, 5
H = A / N


def big_l(a):
    return 0.5 * (a * (math.erf(a) - 1.0) + math.exp(-a * a) / math.sqrt(math.pi))


def fit_interval(i):
    t = np.cos(np.linspace(0.0, np.pi, 400)) * 0.5 + 0.5
    a = (i + t) * H
    y = np.array([big_l(x) for x in a])
    w = 1.0 / (a + y)
    v = np.vander(t, D + 1, increasing=True)
    lawson = np.ones_like(t)
    for _ in range(30):
        c = np.linalg.lstsq(v * (w * lawson)[:, None], y * w * lawson, rcond=None)[0]
        e = np.abs((v @ c - y) * w)
        lawson *= e / e.max() + 1e-3
        lawson /= lawson.mean()
    return c.astype(np.float32)


def check(coefs):
    a = np.linspace(0.0, A, 2_000_001)[1:-1].astype(np.float32)  # (0, A): the callers cut at A
    x = a * np.float32(1.0 / H)
    # The kernels' index: round(max(x − ½, 0)), ties to even (⌊x⌋, or x − 1 with t = 1 at
    # integers).
    i = np.round(np.maximum(x - np.float32(0.5), np.float32(0.0))).astype(np.float32)
    t = (x - i).astype(np.float32)
    k = i.astype(int)
    c = [coefs[k, d] for d in range(D + 1)]
    # Estrin's scheme in f32, in the kernels' order of operations.
    t2 = t * t
    p01 = c[0] + c[1] * t
    p23 = c[2] + c[3] * t
    p45 = c[4] + c[5] * t
    p = p01 + (p23 + p45 * t2) * t2
    lam = (p / a).astype(np.float64)
    ref = np.array([big_l(float(v)) for v in a]) / a.astype(np.float64)
    err = np.abs(lam - ref) / (1.0 + ref)
    rel = np.abs(lam - ref)[ref > 1e-4] / ref[ref > 1e-4]
    print(f"// max |error of 1 + Λ| / (1 + Λ) = {err.max():.3g}; max relative error of Λ > 1e-4: {rel.max():.3g}")


def main():
    coefs = np.array([fit_interval(i) for i in range(N)])
    check(coefs)
    print(f"pub const BECKMANN_AL: [[f32; {N}]; {D + 1}] = [")
    for d in range(D + 1):
        # str() of an np.float32 is its shortest round-trip form (no excess digits for clippy).
        print("    [" + ", ".join(str(c) for c in coefs[:, d]) + "],")
    print("];")


if __name__ == "__main__":
    main()
