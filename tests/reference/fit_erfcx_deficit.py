#!/usr/bin/env python3
"""Generator (not a test) of the rational fit `erfcx_deficit` in crates/brdf/src/special.rs and
shaders/brdf/special.wgsl: h(a) = 1 − √π a erfcx(a), erfcx(a) = exp(a²) erfc(a), on [0, 9].

Beckmann's exact Smith Λ (Heitz 2014, eq. 80) is Λ = (exp(−a²)/(a√π) − erfc(a))/2
= exp(−a²) h(a) / (2√π a): with h fitted directly there is one exponential, no erfc and no
difference of two nearly equal terms (for large a, erfc(a) ≈ exp(−a²)/(a√π) (1 − 1/(2a²))).

h(0) = 1, h(a) → 1/(2a²) as a → ∞, so the fit is P₄(a)/Q₆(a) with Q(0) = 1. The method:
linearised least squares P − h Q = 0 weighted by 1/(h Q_prev) (Sanathanan–Koerner) with
Lawson's multiplicative weights |error|, which drives the maximum relative error towards the
minimax one. Reference h in f64 from math.erfc (erfc(9) = 4.1e-37 is a normal double; the
cancellation 1 − √π a erfcx(a) loses ≤ 3 of its 16 digits at a = 9).

Needs numpy (not a test dependency). Usage: python3 tests/reference/fit_erfcx_deficit.py
"""

import math

import numpy as np


def h64(a):
    return np.array([1.0 - math.sqrt(math.pi) * x * math.exp(x * x) * math.erfc(x) for x in a])


def fit(m, n, a, h, iters=40):
    w = np.ones_like(a)
    q_prev = np.ones_like(a)
    for _ in range(iters):
        cols = [a**k for k in range(m + 1)] + [-h * a**k for k in range(1, n + 1)]
        mat = np.stack(cols, 1)
        wt = np.sqrt(w) / (h * q_prev)
        sol, *_ = np.linalg.lstsq(mat * wt[:, None], h * wt, rcond=None)
        p = sol[: m + 1]
        q = np.concatenate([[1.0], sol[m + 1 :]])
        pv = np.polyval(p[::-1], a)
        qv = np.polyval(q[::-1], a)
        err = (pv / qv - h) / h
        q_prev = qv
        w = np.maximum(w * np.abs(err) / np.sum(w * np.abs(err)), 1e-12)
    return p, q, np.abs(err).max()


def main():
    a = np.concatenate([np.linspace(0, 1, 4000), np.linspace(1, 9, 8000)])
    h = h64(a)
    for m in range(2, 6):
        print(f"degree ({m}, {m + 2}): max relative fit error {fit(m, m + 2, a, h)[2]:.2e}")
    p, q, e = fit(4, 6, a, h)
    pf = [np.float32(x) for x in p]
    qf = [np.float32(x) for x in q]
    print(f"chosen (4, 6): fit error {e:.2e}")
    print("P (a⁰ first):", ", ".join(np.format_float_positional(x, unique=True) for x in pf))
    print("Q (a⁰ first):", ", ".join(np.format_float_positional(x, unique=True) for x in qf))

    def horner(c, x):
        r = c[-1]
        for k in c[-2::-1]:
            r = np.float32(r * x + k)
        return r

    b = np.linspace(0, 9, 400001).astype(np.float32)
    got = (horner(pf, b) / horner(qf, b)).astype(np.float64)
    print(f"f32 Horner with f32 coefficients: max relative error {np.abs(got / h64(b.astype(np.float64)) - 1).max():.2e}")


if __name__ == "__main__":
    main()
