#!/usr/bin/env python3
"""Independent f64 reference for `specula eval` (textbook forms, Python floats and complex).

Reads the eval input format on stdin ({"material", "wo", "wi"} per line) and writes
{"f": [r, g, b], "pdf": p} per line. It re-derives each model from its paper rather than
porting crates/brdf: D and Λ in their tan²θ forms (Walter et al. 2007; Heitz 2014), Beckmann Λ
with math.erf, the Blinn–Phong Smith Λ by Simpson quadrature of the projected-area identity,
the conductor Fresnel with Python complex numbers (Born & Wolf), Oren–Nayar 1994 with acos/tan.
Supported: diffuse, oren_nayar (energy scale 1: use ρ ≤ 0.8), conductor, dielectric;
distributions ggx/beckmann/blinn; maskings; fresnel exact/schlick/none; metals Au, Cu, Ag, Al.
Used by crates/cli/tests/eval_reference.rs; standard library only.
"""
import cmath
import json
import math
import sys

METALS = {
    "Au": ([0.1431189557, 0.3749570432, 1.4424785571], [3.9831604247, 2.3857207478, 1.6032152899]),
    "Cu": ([0.2004376970, 0.9240334304, 1.1022119527], [3.9129485033, 2.4528477015, 2.1421879552]),
    "Ag": ([0.1552646489, 0.1167232965, 0.1383806959], [4.8283433224, 3.1222459278, 2.1469504455]),
    "Al": ([1.6574599595, 0.8803689579, 0.5212287346], [9.2238691996, 6.2695232477, 4.8370012281]),
}


def norm(v):
    n = math.sqrt(sum(x * x for x in v))
    return [x / n for x in v]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


class Mf:
    def __init__(self, dist, ax, ay, lam):
        self.dist, self.lam = dist, lam
        self.ax, self.ay = max(ax, 1e-4), max(ay, 1e-4)

    def tan2_alpha2(self, w):
        # α² tan²θ along w's azimuth: (αx² x² + αy² y²)/z²
        return (self.ax ** 2 * w[0] ** 2 + self.ay ** 2 * w[1] ** 2) / (w[2] ** 2)

    def D(self, m):
        c2 = m[2] * m[2]
        if c2 == 0:
            return 0.0
        e = ((m[0] / self.ax) ** 2 + (m[1] / self.ay) ** 2) / c2  # tan²θ (cos²φ/αx² + sin²φ/αy²)
        if self.dist == "ggx":
            return 1.0 / (math.pi * self.ax * self.ay * c2 * c2 * (1 + e) ** 2)
        if self.dist == "beckmann":
            return math.exp(-e) / (math.pi * self.ax * self.ay * c2 * c2)
        n = max(2 / self.ax ** 2 - 2, 0.0)
        return (n + 2) / (2 * math.pi) * abs(m[2]) ** n

    def Lambda(self, w):
        if w[2] == 0:
            return math.inf
        x = self.tan2_alpha2(w)
        if x == 0:
            return 0.0
        if self.dist == "ggx":
            return (math.sqrt(1 + x) - 1) / 2
        a = 1 / math.sqrt(x)
        if self.lam == "walter":
            return 0.0 if a >= 1.6 else (1 - 1.259 * a + 0.396 * a * a) / (3.535 * a + 2.181 * a * a)
        if self.dist == "beckmann":
            return (math.erf(a) - 1) / 2 + math.exp(-a * a) / (2 * a * math.sqrt(math.pi))
        return blinn_lambda(abs(w[2]), max(2 / self.ax ** 2 - 2, 0.0))

    def G1(self, w):
        return 1 / (1 + self.Lambda(w))


_blinn_cache = {}


def blinn_lambda(c, n):
    """1 + Λ = ∫ max(0, ω·m) D(m) dm / cos θ (Heitz 2014 eq. 17): composite Simpson over θm on
    [0, π/2] (8000 panels), the azimuthal integral of max(0, a + b cos φ) in closed form:
    2π·a if a ≥ b, else 2(a·acos(−a/b) + √(b² − a²))."""
    key = (c, n)
    if key in _blinn_cache:
        return _blinn_cache[key]
    s = math.sqrt(max(0.0, 1 - c * c))
    panels = 8000
    h = (math.pi / 2) / panels
    tot = 0.0
    for i in range(panels + 1):
        th = i * h
        t, st = math.cos(th), math.sin(th)
        a, b = c * t, s * st
        ring = 2 * math.pi * a if a >= b else 2 * (a * math.acos(-a / b) + math.sqrt(b * b - a * a))
        d = (n + 2) / (2 * math.pi) * t ** n
        w = 1 if i in (0, panels) else (4 if i % 2 else 2)
        tot += w * d * ring * st
    val = max(tot * h / 3 / c - 1, 0.0)
    _blinn_cache[key] = val
    return val


def G2(mf, masking, wo, wi, m):
    if masking == "smith_correlated":
        return 1 / (1 + mf.Lambda(wo) + mf.Lambda(wi))
    if masking == "smith_separable":
        return mf.G1(wo) * mf.G1(wi)
    om, im, nm = abs(dot(wo, m)), abs(dot(wi, m)), abs(m[2])
    return min(1.0, 2 * nm * abs(wo[2]) / om, 2 * nm * abs(wi[2]) / im)


def pdf_wm(mf, sampling, w, m):
    if mf.dist == "blinn" or sampling == "full":
        return mf.D(m) * abs(m[2])
    return mf.G1(w) / abs(w[2]) * mf.D(m) * abs(dot(w, m))


def fr_dielectric(ci, eta):
    if ci < 0:
        eta, ci = 1 / eta, -ci
    st2 = (1 - ci * ci) / (eta * eta)
    if st2 >= 1:
        return 1.0
    ct = math.sqrt(1 - st2)
    rs = (ci - eta * ct) / (ci + eta * ct)
    rp = (eta * ci - ct) / (eta * ci + ct)
    return (rs * rs + rp * rp) / 2


def fr_schlick_dielectric(ci, eta):
    f0 = ((eta - 1) / (eta + 1)) ** 2
    if ci < 0:
        eta, ci = 1 / eta, -ci
    if eta < 1:
        st2 = (1 - ci * ci) / (eta * eta)
        if st2 >= 1:
            return 1.0
        ci = math.sqrt(1 - st2)
    return f0 + (1 - f0) * (1 - ci) ** 5


def fr_conductor(ci, eta, k):
    ci = min(max(ci, 0.0), 1.0)
    n = complex(eta, k)
    ct = cmath.sqrt(1 - (1 - ci * ci) / (n * n))
    rs = (ci - n * ct) / (ci + n * ct)
    rp = (n * ci - ct) / (n * ci + ct)
    return (abs(rs) ** 2 + abs(rp) ** 2) / 2


def eval_case(mat, wo, wi):
    bsdf = mat.get("bsdf", "diffuse")
    rho = mat.get("reflectance", 0.5)
    rho = [rho] * 3 if not isinstance(rho, list) else rho
    if bsdf in ("diffuse", "oren_nayar"):
        if wo[2] * wi[2] <= 0:
            return [0, 0, 0], 0.0
        if wo[2] < 0:
            wo, wi = [wo[0], wo[1], -wo[2]], [wi[0], wi[1], -wi[2]]
        pdf = wi[2] / math.pi
        if bsdf == "diffuse":
            return [r / math.pi for r in rho], pdf
        s2 = mat.get("sigma", 0.0) ** 2
        to, ti = math.acos(min(1, wo[2])), math.acos(min(1, wi[2]))
        so, si = math.sin(to), math.sin(ti)
        cdp = 0.0 if so == 0 or si == 0 else max(-1, min(1, (wo[0] * wi[0] + wo[1] * wi[1]) / (so * si)))
        al, be = max(to, ti), min(to, ti)
        c1 = 1 - 0.5 * s2 / (s2 + 0.33)
        c2 = 0.45 * s2 / (s2 + 0.09) * (math.sin(al) if cdp >= 0 else math.sin(al) - (2 * be / math.pi) ** 3)
        c3 = 0.125 * s2 / (s2 + 0.09) * (4 * al * be / math.pi ** 2) ** 2
        l1 = c1 + cdp * c2 * math.tan(be) + (1 - abs(cdp)) * c3 * math.tan((al + be) / 2)
        l2 = 0.17 * s2 / (s2 + 0.13) * (1 - cdp * (2 * be / math.pi) ** 2)
        return [(r * max(l1, 0) + r * r * max(l2, 0)) / math.pi for r in rho], pdf
    a = mat.get("alpha", 0.1)
    ax, ay = (a, a) if not isinstance(a, list) else a
    if max(ax, ay) < 1e-3:
        return [0, 0, 0], 0.0
    mf = Mf(mat.get("distribution", "ggx"), ax, ay, mat.get("lambda", "exact"))
    masking = mat.get("masking", "smith_correlated")
    sampling = mat.get("sampling", "visible")
    fmode = mat.get("fresnel", "exact")
    if bsdf == "conductor":
        if wo[2] * wi[2] <= 0:
            return [0, 0, 0], 0.0
        if wo[2] < 0:
            wo, wi = [wo[0], wo[1], -wo[2]], [wi[0], wi[1], -wi[2]]
        m = norm([wo[i] + wi[i] for i in range(3)])
        dg = mf.D(m) * G2(mf, masking, wo, wi, m) / (4 * wo[2] * wi[2])
        c = dot(wo, m)
        if fmode == "none":
            F = [1.0] * 3
        elif fmode == "schlick":
            f0 = mat["reflectance"] if isinstance(mat["reflectance"], list) else [mat["reflectance"]] * 3
            F = [f + (1 - f) * (1 - c) ** 5 for f in f0]
        else:
            eta, k = METALS[mat["metal"]] if "metal" in mat else (mat["eta"], mat["k"])
            F = [fr_conductor(c, eta[i], k[i]) for i in range(3)]
        pdf = pdf_wm(mf, sampling, wo, m) / (4 * c)
        return [f * dg for f in F], pdf
    # dielectric
    eta = mat.get("int_ior", 1.5) / mat.get("ext_ior", 1.0)
    if eta == 1:
        return [0, 0, 0], 0.0
    co, ci = wo[2], wi[2]
    refl = co * ci > 0
    etap = 1.0 if refl else (eta if co > 0 else 1 / eta)
    m = norm([wi[i] * etap + wo[i] for i in range(3)])
    if m[2] < 0:
        m = [-x for x in m]
    if dot(m, wi) * ci < 0 or dot(m, wo) * co < 0:
        return [0, 0, 0], 0.0
    fr = {"exact": fr_dielectric, "schlick": fr_schlick_dielectric}.get(fmode, lambda c, e: 1.0)
    F = fr(dot(wo, m), eta)
    D, G = mf.D(m), G2(mf, masking, wo, wi, m)
    pm = pdf_wm(mf, sampling, wo, m)
    if refl:
        return [D * G * F / abs(4 * co * ci)] * 3, pm / (4 * abs(dot(wo, m))) * F
    im, om = dot(wi, m), dot(wo, m)
    den = (im + om / etap) ** 2
    v = D * (1 - F) * G * abs(im * om / (ci * co * den)) / etap ** 2
    return [v] * 3, pm * abs(im) / den * (1 - F)


def main():
    for line in sys.stdin:
        case = json.loads(line)
        wo, wi = norm(case["wo"]), norm(case["wi"])
        f, p = eval_case(case["material"], wo, wi)
        print(json.dumps({"f": f, "pdf": p}))


if __name__ == "__main__":
    main()
