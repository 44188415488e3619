#!/usr/bin/env python3
"""Independent f64 reference for `specula eval` (textbook forms, Python floats and complex).

Reads the eval input format on stdin ({"material", "wo", "wi"} per line) and writes
{"f": [r, g, b], "pdf": p} per line. It re-derives each model from its paper rather than
porting crates/brdf: D and Λ in their tan²θ forms (Walter et al. 2007; Heitz 2014), Beckmann Λ
with math.erf, the Blinn–Phong Smith Λ by Simpson quadrature of the projected-area identity,
the conductor Fresnel with Python complex numbers (Born & Wolf), Oren–Nayar 1994 with acos/tan.
Supported: diffuse, oren_nayar (with the energy scale 1/max(1, max albedo), the albedo by
quadrature at θo = 90°), conductor (every metal preset, explicit eta/k, ext_ior), dielectric,
smooth plastic (the classic closed form with F̄_dr,int by quadrature); distributions
ggx/beckmann/blinn; maskings; fresnel exact/schlick/none. Not supported (an error, not a
silent value): multiscatter and rough plastic, whose tabulated E(μ) a pure-Python quadrature
could not reproduce to the table's 1% at grazing within the test's time (a 48² midpoint rule
was 3% off at cos θ = 0.04); `crates/brdf/tests/energy.rs` checks those against Rust f64
quadratures instead.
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
    # the remaining presets of crates/brdf/src/conductor.rs (input data, as the crate gives them)
    "Cr": ([4.369683, 2.9167025, 1.6547005], [5.206434, 4.2313645, 3.7549467]),
    "Fe": ([3.5144254, 2.7698877, 2.3018315], [3.6950393, 2.7861168, 2.4930296]),
    "Ni": ([2.3672754, 1.6633583, 1.4670554], [4.498833, 3.0501644, 2.3454275]),
    "Ti": ([3.2754166, 2.3797734, 2.0247452], [4.57243, 3.2245224, 2.727741]),
    "W": ([4.370703, 3.3002972, 2.9982667], [3.500678, 2.6048653, 2.273193]),
}

def cosine_mean(g):
    """2∫₀¹ g(μ) μ dμ, midpoint rule in x = √μ (2μ dμ = 4x³ dx), 24 nodes."""
    n = 24
    return sum(g(((i + 0.5) / n) ** 2) * 4 * ((i + 0.5) / n) ** 3 / n for i in range(n))


def fdr(eta):
    """F̄ = 2∫₀¹ F(μ, η) μ dμ of the dielectric Fresnel seen from the side of relative IOR
    η: μc² of total internal reflection (μc = √(1 − η²) when η < 1), plus Simpson (2000 panels)
    on [μc, 1] in μ = μc + (1 − μc)t², which removes the √ edge at the critical angle."""
    mu_c = math.sqrt(max(0.0, 1 - eta * eta))
    n = 2000
    h = 1.0 / n
    tot = 0.0
    for i in range(n + 1):
        t = i * h
        mu = mu_c + (1 - mu_c) * t * t
        w = 1 if i in (0, n) else (4 if i % 2 else 2)
        tot += w * 2 * fr_dielectric(mu, eta) * mu * 2 * (1 - mu_c) * t
    return mu_c * mu_c + tot * h / 3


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
        scale = [1 / max(1.0, x) for x in on_max_albedo(mat.get("sigma", 0.0), rho)]
        return [x * sc for x, sc in zip(oren_nayar(mat.get("sigma", 0.0), rho, wo, wi), scale)], pdf
    return eval_microfacet(bsdf, mat, rho, wo, wi)


_on_cache = {}


def on_max_albedo(sigma, rho):
    """Per-channel albedo of the published Oren–Nayar model at θo = 90° (where it peaks). With
    f = (ρ L1 + ρ² L2)/π the albedo is ρ A1 + ρ² A2, A1 and A2 integrated once per σ."""
    a1, a2 = on_albedo_parts(sigma)
    return [r * a1 + r * r * a2 for r in rho]


def on_albedo_parts(sigma):
    """(A1, A2) = albedos at θo = 90° of the ρ and ρ² terms: composite Simpson (200 panels) in
    w with θi = (π/2)(1 − w²), which smooths the √ behaviour of f cos θi at the horizon (a plain
    Simpson in θi was still 2e-4 off at 1600 panels; this one moves < 1e-8 from 200 to 1600),
    × midpoint over φi ∈ [0, π] (128 nodes, doubled by symmetry)."""
    if sigma in _on_cache:
        return _on_cache[sigma]
    wo = [1.0, 0.0, 0.0]
    nt, npp = 200, 128
    h = 1.0 / nt
    t1 = t2 = 0.0
    for i in range(nt + 1):
        v = i * h
        th = math.pi / 2 * (1 - v * v)
        w = (1 if i in (0, nt) else (4 if i % 2 else 2)) * math.pi * v
        st, ct = math.sin(th), math.cos(th)
        if ct <= 0:
            continue
        for j in range(npp):
            ph = math.pi * (j + 0.5) / npp
            wi = [st * math.cos(ph), st * math.sin(ph), ct]
            # ρ = 1 gives L1 + L2, ρ = 2 gives 2 L1 + 4 L2: solve for each part
            f1 = oren_nayar(sigma, [1.0], wo, wi)[0]
            f2 = oren_nayar(sigma, [2.0], wo, wi)[0]
            t1 += w * (2 * f1 - f2 / 2) * ct * st
            t2 += w * (f2 / 2 - f1) * ct * st
    val = tuple(t * h / 3 * 2 * math.pi / npp for t in (t1, t2))
    _on_cache[sigma] = val
    return val


def oren_nayar(sigma, rho, wo, wi):
    s2 = sigma ** 2
    to, ti = math.acos(min(1, wo[2])), math.acos(min(1, wi[2]))
    so, si = math.sin(to), math.sin(ti)
    cdp = 0.0 if so == 0 or si == 0 else max(-1, min(1, (wo[0] * wi[0] + wo[1] * wi[1]) / (so * si)))
    al, be = max(to, ti), min(to, ti)
    c1 = 1 - 0.5 * s2 / (s2 + 0.33)
    c2 = 0.45 * s2 / (s2 + 0.09) * (math.sin(al) if cdp >= 0 else math.sin(al) - (2 * be / math.pi) ** 3)
    c3 = 0.125 * s2 / (s2 + 0.09) * (4 * al * be / math.pi ** 2) ** 2
    l1 = c1 + cdp * c2 * math.tan(be) + (1 - abs(cdp)) * c3 * math.tan((al + be) / 2)
    l2 = 0.17 * s2 / (s2 + 0.13) * (1 - cdp * (2 * be / math.pi) ** 2)
    return [(r * max(l1, 0) + r * r * max(l2, 0)) / math.pi for r in rho]


def smooth_plastic(mat, rho, wo, wi):
    """Smooth coat over Lambert: ρ(1 − F(μo))(1 − F(μi)) / (π η² (1 − ρ F̄_dr,int)) (the
    classic smooth plastic), pdf (1 − P)·cos θi/π with P = F(μo)/(F(μo) + (1 − F(μo))ρ̄)."""
    if wo[2] * wi[2] <= 0:
        return [0, 0, 0], 0.0
    mo, mi = abs(wo[2]), abs(wi[2])
    eta = mat.get("int_ior", 1.5) / mat.get("ext_ior", 1.0)
    fmode = mat.get("fresnel", "exact")
    fr = {"exact": fr_dielectric, "schlick": fr_schlick_dielectric}.get(fmode, lambda c, e: 1.0)
    fo, fi = fr(mo, eta), fr(mi, eta)
    fint = fdr(1 / eta) if fmode == "exact" else 1 - (1 - cosine_mean(lambda m: fr(m, eta))) / eta ** 2
    f = [r * (1 - fo) * (1 - fi) / (math.pi * eta * eta * (1 - r * fint)) for r in rho]
    rbar = sum(rho) / 3
    den = fo + (1 - fo) * rbar
    ps = fo / den if den > 0 else 1.0
    return f, (1 - ps) * mi / math.pi


def eval_microfacet(bsdf, mat, rho, wo, wi):
    a = mat.get("alpha", 0.1)
    ax, ay = (a, a) if not isinstance(a, list) else a
    if bsdf == "plastic" and max(ax, ay) < 1e-3:
        return smooth_plastic(mat, rho, wo, wi)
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
            ext = mat.get("ext_ior", 1.0)
            eta, k = [e / ext for e in eta], [x / ext for x in k]
            F = [fr_conductor(c, eta[i], k[i]) for i in range(3)]
        pdf = pdf_wm(mf, sampling, wo, m) / (4 * c)
        if mat.get("multiscatter", False):
            raise ValueError("multiscatter is not supported by the reference")
        return [x * dg for x in F], pdf
    if bsdf == "plastic":
        raise ValueError("rough plastic is not supported by the reference")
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
