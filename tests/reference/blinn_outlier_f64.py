"""The Blinn–Phong CPU–GPU outlier of `docs/charts/failure-cpu-vs-gpu` against f64+ (mpmath,
40 digits): the worst probe's sample weight F · G2 · (wo·m) / (cos θo cos θm) with Smith Λ of
Blinn–Phong by adaptive quadrature of Λ = (1/c) ∫₀ˢ (n+2) tⁿ (s √(1−t²)/π) g(r) dt (the
formula of `blinn_lambda` in crates/brdf/src/microfacet.rs), the inputs printed by
`cargo run --release -p specula-charts --example gpu_worst` (probe) and `--example blinn_f64`
(α, the CPU's f32 Λ, Au's η and k). Run: `python3 tests/reference/blinn_outlier_f64.py`.
At large n Blinn–Phong matches Beckmann at the same α, whose closed-form Λ at this wo is
44.586: a check of the quadrature."""
from mpmath import mp, mpf, sqrt, acos, pi, quad, cos, sin
mp.dps = 40
a = mpf(1.037786e-2)
import struct
def f32(x): return mpf(struct.unpack('f', struct.pack('f', x))[0])
a = f32(1.037786e-2)
n = 2/a**2 - 2
wo = [f32(1.0), mpf(0), f32(6.493816e-5)]
wi = [f32(-0.99885255), f32(0.00033084847), f32(0.047892343)]
def norm(v):
    l = sqrt(sum(x*x for x in v)); return [x/l for x in v]
def lam(w):
    w = norm(w); c = w[2]; s = sqrt(1 - c*c)
    def g(r):
        r = min(r, mpf(1)); return sqrt(1 - r*r) - r*acos(r)
    def integrand(t):
        sm = sqrt(1 - t*t)
        return (n + 2) * t**n * (s*sm/pi) * g(c*t/(s*sm))
    # t^n concentrates near t = s: split the range
    pts = [mpf(0), s*(1-mpf(10)/n), s*(1-mpf(1)/n), s*(1-mpf('0.01')/n), s]
    pts = [p for p in pts if p >= 0]
    return quad(integrand, pts) / c
lo, li = lam(wo), lam(wi)
print("Lambda_o f64+", mp.nstr(lo, 12), " Lambda_i", mp.nstr(li, 6))
won, win = norm(wo), norm(wi)
h = [x + y for x, y in zip(won, win)]; m = norm(h)
cos_om = sum(x*y for x, y in zip(won, m))
eta, k = f32(0.14311896), f32(3.9831605)
def fr_cond(ci, eta, k):
    # exact unpolarized conductor Fresnel (pbrt-v4 FrComplex)
    from mpmath import mpc
    e = mpc(eta, k)
    sin2 = 1 - ci*ci
    sin2t = sin2 / (e*e)
    cost = sqrt(1 - sin2t)
    rpar = (e*ci - cost)/(e*ci + cost)
    rper = (ci - e*cost)/(ci + e*cost)
    return (abs(rpar)**2 + abs(rper)**2)/2
F = fr_cond(cos_om, eta, k)
G2 = 1/(1 + lo + li)
w = F * G2 * cos_om / (won[2] * m[2])
print("F", mp.nstr(F, 10), "G2", mp.nstr(G2, 10), "weight f64+", mp.nstr(w, 12))
cpu, gpu = mpf('8.048653602600098'), mpf('8.049481391906738')
print("CPU rel err", mp.nstr((cpu - w)/w, 4), " GPU rel err", mp.nstr((gpu - w)/w, 4))
cpul = mpf('44.565258')
print("CPU f32 Lambda_o rel err", mp.nstr((cpul - lo)/lo, 4))
