//! Microfacet normal distributions: D, Smith Λ and G1, sampling of the full NDF and of the
//! distribution of visible normals, with their pdfs. Twin: `shaders/brdf/microfacet.wgsl`.
//!
//! Sources (m is the microfacet normal, all in the local frame, z = macro normal):
//! - GGX / Trowbridge–Reitz: Walter et al. 2007, eq. 33 (D) and 34 (G1); anisotropic form from
//!   Heitz 2014, eq. 85: D(m) = 1 / (π αx αy ((mx/αx)² + (my/αy)² + mz²)²) — the product form
//!   with the components written out, so there is no 1 − cos² cancellation near the pole.
//!   Λ(ω) = (√(1 + α²tan²θ) − 1)/2 (Heitz 2014, eq. 86), evaluated as
//!   x / (2(1 + √(1 + x))) with x = (αx²ωx² + αy²ωy²)/ωz² so it stays exact for small x.
//! - Beckmann: Walter et al. 2007, eq. 25: D(m) = exp(−((mx/αx)² + (my/αy)²)/mz²)/(π αx αy mz⁴);
//!   Λ = (erf(a) − 1)/2 + exp(−a²)/(2a√π), a = 1/(α tanθ) (Heitz 2014, eq. 80), evaluated as
//!   L(a)/a with L = a Λ, smooth and bounded, a piecewise quintic (`special::beckmann_al`): no
//!   exponential and no cancelling difference (the WGSL twin keeps exp(−a²) h(a)/(2√π a),
//!   `special::erfcx_deficit`: a table look-up is cheap on CPU lanes only). Walter's rational
//!   fit (eq. 27) is available as the named option [`LambdaMode::Walter`].
//! - Blinn–Phong: Blinn 1977 with the normalisation of Walter et al. 2007, eq. 30:
//!   D(m) = (n + 2)/(2π) cosⁿθm, n = 2/α² − 2 (clamped at 0 for α > 1), isotropic only.
//!   Its exact Smith Λ has no closed form: from the projected-area identity (Heitz 2014, eq. 17)
//!   1 + Λ(ω) = ∫ max(0, ω·m) D(m) dm / cos θ. The azimuthal integral is done in closed form;
//!   on the part where all facets are front-facing (cos θm ≥ sin θ) the result is
//!   cos θ (1 − sin^{n+2} θ); the rest is a 16-point Gauss–Legendre rule in u = cos^{n+1} θm,
//!   which absorbs the cosⁿ peak. Λ itself is integrated as the excess over ω·m on that rest,
//!   so there is no subtraction (see `blinn_lambda`).
//! - Visible-normal sampling: GGX, the distribution of Heitz 2018, "Sampling the GGX
//!   Distribution of Visible Normals", JCGT 7(4), drawn with the spherical-cap mapping of Dupuy &
//!   Benyoub 2023, "Sampling Visible GGX Normals with Spherical Caps", CGF 42(8); Beckmann, Jakob 2014, "An Improved Visible Normal Sampling
//!   Routine for the Beckmann Distribution", with the numerically robust inversion of pbrt-v3
//!   (`BeckmannSample11`, special case when cos θ rounds to 1). pdf: D_ω(m) =
//!   G1(ω) |ω·m| D(m) / |cos θ| (Heitz & d'Eon 2014, eq. 2).
//! - Full-NDF sampling (pdf D(m) cos θm): Walter et al. 2007, eqs. 28, 35 and 29 (Blinn via
//!   cos θm = u^{1/(n+2)}).

use crate::frame::{cos_theta, same_side, sin2_theta};
use crate::lane::{Lane, V3};
use crate::special::{
    GL16_LN_X, GL16_W, beckmann_al, erf_inv, erf_inv_1p, erfc, exp_nonpositive, expm1,
};
use glam::{Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, PI};

/// Below this α (max of αx, αy) a lobe is treated as perfectly smooth: a delta lobe
/// (the threshold of pbrt-v4's `EffectivelySmooth`).
pub const SMOOTH_ALPHA: f32 = 1e-3;

/// Lower clamp for each α of a rough lobe, so that D, its peak 1/(π αx αy) and the sampling
/// transforms stay within f32 range when only one of αx, αy is tiny.
pub const MIN_ALPHA: f32 = 1e-4;

/// The microfacet normal distribution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum DistributionKind {
    Beckmann = 0,
    Ggx = 1,
    Blinn = 2,
}

/// How Smith's Λ is evaluated for Beckmann and Blinn–Phong.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum LambdaMode {
    /// The exact Smith Λ (erf form for Beckmann, quadrature for Blinn–Phong).
    Exact = 0,
    /// Walter et al. 2007 eq. 27 rational approximation (Blinn–Phong via its Beckmann α).
    Walter = 1,
}

/// Which normals a lobe samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum SamplingMode {
    /// Distribution of visible normals (default; Blinn–Phong falls back to `Full`).
    Visible = 0,
    /// The full NDF, pdf D(m) cos θm.
    Full = 1,
}

/// A microfacet distribution with its widths.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Microfacet {
    pub kind: DistributionKind,
    pub alpha_x: f32,
    pub alpha_y: f32,
    pub lambda_mode: LambdaMode,
    pub sampling: SamplingMode,
}

/// Blinn–Phong exponent n = 2/α² − 2, clamped at 0 (α > 1 would give n < 0, a D that diverges
/// at the horizon).
#[inline]
pub fn blinn_exponent(alpha: f32) -> f32 {
    (2.0 / (alpha * alpha) - 2.0).max(0.0)
}

impl Microfacet {
    /// A distribution; each α is clamped to ≥ [`MIN_ALPHA`] unless the lobe is smooth.
    pub fn new(kind: DistributionKind, alpha_x: f32, alpha_y: f32) -> Self {
        let smooth = alpha_x.max(alpha_y) < SMOOTH_ALPHA;
        let (ax, ay) = if smooth {
            (alpha_x, alpha_y)
        } else {
            (alpha_x.max(MIN_ALPHA), alpha_y.max(MIN_ALPHA))
        };
        let sampling = if kind == DistributionKind::Blinn {
            SamplingMode::Full
        } else {
            SamplingMode::Visible
        };
        Self {
            kind,
            alpha_x: ax,
            alpha_y: ay,
            lambda_mode: LambdaMode::Exact,
            sampling,
        }
    }

    /// Same distribution with another Λ mode.
    pub fn with_lambda(mut self, mode: LambdaMode) -> Self {
        self.lambda_mode = mode;
        self
    }

    /// Same distribution with another sampling mode (Blinn–Phong always samples the full NDF).
    pub fn with_sampling(mut self, mode: SamplingMode) -> Self {
        if self.kind != DistributionKind::Blinn {
            self.sampling = mode;
        }
        self
    }

    /// True when the lobe is a delta (max α below [`SMOOTH_ALPHA`]).
    #[inline]
    pub fn effectively_smooth(&self) -> bool {
        self.alpha_x.max(self.alpha_y) < SMOOTH_ALPHA
    }

    /// The normal distribution D(m), even in mz (a facet and its flip have the same density).
    pub fn d(&self, m: Vec3) -> f32 {
        let z2 = m.z * m.z;
        if z2 == 0.0 {
            return 0.0;
        }
        let (ax, ay) = (self.alpha_x, self.alpha_y);
        match self.kind {
            DistributionKind::Ggx => ggx_d_h(
                1.0 / ax,
                1.0 / ay,
                FRAC_1_PI / (ax * ay),
                V3::from_vec3(m),
                1.0,
            ),
            DistributionKind::Beckmann => beckmann_d_h(
                1.0 / ax,
                1.0 / ay,
                FRAC_1_PI / (ax * ay),
                V3::from_vec3(m),
                1.0,
            ),
            DistributionKind::Blinn => {
                let n = blinn_exponent(ax);
                (n + 2.0) * 0.5 * FRAC_1_PI * blinn_log_cos_pow(n, m.x * m.x + m.y * m.y, z2).exp()
            }
        }
    }

    /// Smith's Λ(ω); +∞ on the horizon.
    pub fn lambda(&self, w: Vec3) -> f32 {
        let z2 = w.z * w.z;
        let s2 = self.alpha_x * self.alpha_x * w.x * w.x + self.alpha_y * self.alpha_y * w.y * w.y;
        if z2 == 0.0 {
            return if s2 > 0.0 { f32::INFINITY } else { 0.0 };
        }
        match (self.kind, self.lambda_mode) {
            (DistributionKind::Ggx, _) => {
                let x = s2 / z2;
                x / (2.0 * (1.0 + (1.0 + x).sqrt()))
            }
            (DistributionKind::Beckmann, LambdaMode::Exact) => beckmann_lambda(w.z.abs(), s2),
            (_, LambdaMode::Walter) => walter_lambda(w.z.abs(), s2),
            (DistributionKind::Blinn, LambdaMode::Exact) => {
                blinn_lambda(w.z.abs(), sin2_theta(w), blinn_exponent(self.alpha_x))
            }
        }
    }

    /// Smith's monodirectional masking G1(ω) = 1 / (1 + Λ(ω)).
    #[inline]
    pub fn g1(&self, w: Vec3) -> f32 {
        1.0 / (1.0 + self.lambda(w))
    }

    /// pdf of [`Self::sample_wm`] for normal `m` given direction `w` (solid-angle measure on m).
    pub fn pdf_wm(&self, w: Vec3, m: Vec3) -> f32 {
        match self.sampling {
            SamplingMode::Visible => self.d_visible(w, m),
            SamplingMode::Full => self.d(m) * m.z.abs(),
        }
    }

    /// The distribution of visible normals D_ω(m) = G1(ω) |ω·m| D(m) / |cos θ|.
    pub fn d_visible(&self, w: Vec3, m: Vec3) -> f32 {
        let c = cos_theta(w).abs();
        if c == 0.0 {
            return 0.0;
        }
        self.g1(w) / c * self.d(m) * w.dot(m).abs()
    }

    /// Samples a microfacet normal in the upper hemisphere (for `w` in either hemisphere; a
    /// lower `w` is flipped up first, like pbrt-v4).
    pub fn sample_wm(&self, w: Vec3, u: Vec2) -> Vec3 {
        match self.sampling {
            SamplingMode::Visible => self.sample_visible(w, u),
            SamplingMode::Full => self.sample_full(u),
        }
    }

    /// Samples the full NDF, pdf D(m) cos θm (Walter et al. 2007 eqs. 28, 29, 35).
    pub fn sample_full(&self, u: Vec2) -> Vec3 {
        let (ax, ay) = (self.alpha_x, self.alpha_y);
        // For an anisotropic width the azimuth is drawn in the stretched space: the stretch
        // (αx cos φ', αy sin φ') keeps D's elliptic symmetry (Heitz 2014, §5.3).
        let phi_s = 2.0 * PI * u.y;
        let (sp, cp) = phi_s.sin_cos();
        let dir = Vec2::new(ax * cp, ay * sp);
        let len2 = dir.length_squared();
        let a2 = len2; // α² along the sampled azimuth: 1/(cos²φ/αx² + sin²φ/αy²) = |dir|² here
        let dir = if len2 > 0.0 {
            dir / len2.sqrt()
        } else {
            Vec2::X
        };
        // tan²θm from the radial CDF; Blinn in terms of cos²θm = u^{2/(n+2)}.
        let (sin_t, cos_t) = match self.kind {
            DistributionKind::Ggx => {
                let t2 = a2 * u.x / (1.0 - u.x).max(f32::MIN_POSITIVE);
                let c = 1.0 / (1.0 + t2).sqrt();
                ((t2).sqrt() * c, c)
            }
            DistributionKind::Beckmann => {
                let t2 = -a2 * (-u.x).ln_1p();
                let c = 1.0 / (1.0 + t2).sqrt();
                (t2.sqrt() * c, c)
            }
            DistributionKind::Blinn => {
                let n = blinn_exponent(ax);
                let e = 2.0 * u.x.max(f32::MIN_POSITIVE).ln() / (n + 2.0);
                let s2 = (-expm1(e)).clamp(0.0, 1.0);
                (s2.sqrt(), e.exp().sqrt())
            }
        };
        Vec3::new(sin_t * dir.x, sin_t * dir.y, cos_t).normalize()
    }

    /// Samples the distribution of visible normals as seen from `w`.
    pub fn sample_visible(&self, w: Vec3, u: Vec2) -> Vec3 {
        match self.kind {
            DistributionKind::Ggx => sample_ggx_vndf(w, self.alpha_x, self.alpha_y, u),
            DistributionKind::Beckmann => sample_beckmann_vndf(w, self.alpha_x, self.alpha_y, u),
            DistributionKind::Blinn => self.sample_full(u),
        }
    }
}

/// GGX D(m) for m = h/|h| from the unnormalised h and `len2` = |h|² (Heitz 2014, eq. 85, with
/// the normalisation folded in): D = d_norm (|h|² / t)², t = (hx/αx)² + (hy/αy)² + hz², and
/// `d_norm` = 1/(π αx αy), `inv_ax` = 1/αx, `inv_ay` = 1/αy precomputed per material. The
/// half vector is never normalised (one division, no square root).
#[inline(always)]
pub fn ggx_d_h<L: Lane>(inv_ax: f32, inv_ay: f32, d_norm: f32, h: V3<L>, len2: L) -> L {
    let sx = h.x * L::splat(inv_ax);
    let sy = h.y * L::splat(inv_ay);
    let r = len2 / (sx * sx + sy * sy + h.z * h.z);
    L::splat(d_norm) * r * r
}

/// ℓ(ω) = √(αx²ωx² + αy²ωy² + ωz²) = |ωz| √(1 + α²tan²θ) for `ax2` = αx², `ay2` = αy²: the GGX
/// Smith terms in product form, 1 + Λ(ω) = (|ωz| + ℓ)/(2|ωz|) (Heitz 2014, eq. 86), so
/// G1 = 2|ωz|/(|ωz| + ℓ) and the height-correlated G2/(4 cos θo cos θi) =
/// 1/(2(ℓo |cos θi| + ℓi |cos θo|)) (Heitz 2014, eq. 99) — sums of positive terms only.
#[inline(always)]
pub fn ggx_lambda_len<L: Lane>(ax2: f32, ay2: f32, w: V3<L>) -> L {
    (L::splat(ax2) * w.x * w.x + L::splat(ay2) * w.y * w.y + w.z * w.z).sqrt()
}

/// Per-material constants of a microfacet width (αx, αy) for the fused lane kernels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlphaConsts {
    pub inv_ax: f32,
    pub inv_ay: f32,
    pub ax2: f32,
    pub ay2: f32,
    /// 1/(π αx αy).
    pub d_norm: f32,
}

impl AlphaConsts {
    pub fn new(ax: f32, ay: f32) -> Self {
        Self {
            inv_ax: 1.0 / ax,
            inv_ay: 1.0 / ay,
            ax2: ax * ax,
            ay2: ay * ay,
            d_norm: FRAC_1_PI / (ax * ay),
        }
    }
}

/// A distribution with Smith height-correlated masking and visible-normal sampling, as the
/// fused lane kernels of the conductor and the dielectric use it: D from the unnormalised half
/// vector, and the two masking terms as denominators,
///
/// ```text
/// G2(wo, wi)/(4 c_o c_i) = 1/Vd,   G1(wo)/(4 c_o) = 1/Pd
/// ```
///
/// (Heitz 2014 eqs. 98–99; the visible-normal pdf of a reflection is D/Pd, Heitz 2018 eq. 3
/// with the Jacobian 1/(4 wo·m) of Walter et al. 2007 eq. 14).
pub trait LaneNdf: Copy {
    /// D(h/|h|) from h (any sign of h_z) and |h|².
    fn d<L: Lane>(&self, h: V3<L>, len2: L) -> L;
    /// (Vd, Pd) for wo, wi with z = c_o, c_i ≥ 0 (the absolute cosines).
    fn vis_pdf_den<L: Lane>(&self, wo: V3<L>, wi: V3<L>) -> (L, L);
}

/// GGX: Vd = 2(ℓo c_i + ℓi c_o), Pd = 2(c_o + ℓo), ℓ from [`ggx_lambda_len`] (sums of positive
/// terms only).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GgxNdf(pub AlphaConsts);

impl LaneNdf for GgxNdf {
    #[inline(always)]
    fn d<L: Lane>(&self, h: V3<L>, len2: L) -> L {
        ggx_d_h(self.0.inv_ax, self.0.inv_ay, self.0.d_norm, h, len2)
    }
    #[inline(always)]
    fn vis_pdf_den<L: Lane>(&self, wo: V3<L>, wi: V3<L>) -> (L, L) {
        let lo = ggx_lambda_len(self.0.ax2, self.0.ay2, wo);
        let li = ggx_lambda_len(self.0.ax2, self.0.ay2, wi);
        let two = L::splat(2.0);
        (two * (lo * wi.z + li * wo.z), two * (wo.z + lo))
    }
}

/// Beckmann with the exact Λ ([`beckmann_lambda`]) or Walter's rational one
/// ([`walter_lambda`], the material's `"lambda": "walter"`, what Mitsuba 3 and pbrt-v3 use):
/// Vd = 4 c_o c_i (1 + Λo + Λi), Pd = 4 c_o (1 + Λo). The mode is one per material, so its
/// branch is the same for every lane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeckmannNdf(pub AlphaConsts, pub LambdaMode);

impl LaneNdf for BeckmannNdf {
    #[inline(always)]
    fn d<L: Lane>(&self, h: V3<L>, len2: L) -> L {
        beckmann_d_h(self.0.inv_ax, self.0.inv_ay, self.0.d_norm, h, len2)
    }
    #[inline(always)]
    fn vis_pdf_den<L: Lane>(&self, wo: V3<L>, wi: V3<L>) -> (L, L) {
        let s2 = |w: V3<L>| L::splat(self.0.ax2) * w.x * w.x + L::splat(self.0.ay2) * w.y * w.y;
        let (lo, li) = match self.1 {
            LambdaMode::Exact => (beckmann_lambda(wo.z, s2(wo)), beckmann_lambda(wi.z, s2(wi))),
            LambdaMode::Walter => (walter_lambda(wo.z, s2(wo)), walter_lambda(wi.z, s2(wi))),
        };
        let one = L::splat(1.0);
        let four_co = L::splat(4.0) * wo.z;
        (four_co * wi.z * (one + lo + li), four_co * (one + lo))
    }
}

/// The shared part of the fused microfacet *reflection* kernels (conductor, plastic coat):
/// for a pair mirrored to the upper hemisphere (x, y unchanged, c_o = |cos θo|,
/// c_i = |cos θi|), h = wo + wi unnormalised, and (Vd, Pd) of [`LaneNdf::vis_pdf_den`]:
///
/// ```text
/// D/Vd = D G2/(4 c_o c_i),   pdf = D/Pd = D G1(wo)/(4 c_o),   cos = wo·h/|h|
/// ```
///
/// (Walter et al. 2007 eqs. 14 and 20; Heitz 2018 eq. 3 for the visible-normal pdf, where the
/// |wo·m| of D_wo cancels the Jacobian 1/(4 wo·m)). Returns (valid, D/Vd, pdf, cos): `valid`
/// is "both directions on one side", by the signs and off the horizon ([`same_side`]:
/// |cos| ≥ `frame::COS_HORIZON`), and the pair representable: |h|² a normal f32 and Vd > 0
/// (a guard: off the horizon |h|² ≥ (c_o + c_i)² ≥ 4e-18 and Vd ∝ c_o c_i ≥ 1e-18, where
/// D(h, |h|²) and D/Vd would otherwise be 0/0): f = pdf = 0 there, never NaN. The pdf is also 0 where the facet is back-facing
/// (wo·h ≤ 0; it is 1 + wo·wi ≥ 0 for unit vectors). The caller multiplies D/Vd by its
/// Fresnel term at the [`HalfCos`] and selects on `valid`.
#[inline(always)]
pub fn reflection_lanes<L: Lane, N: LaneNdf>(
    ndf: &N,
    wo: V3<L>,
    wi: V3<L>,
) -> (L::Mask, L, L, HalfCos<L>) {
    let zero = L::splat(0.0);
    let co = wo.z.abs();
    let ci = wi.z.abs();
    let h = V3::new(wo.x + wi.x, wo.y + wi.y, co + ci);
    let len2 = h.dot(h);
    let oh = wo.x * h.x + wo.y * h.y + co * h.z;
    let d = ndf.d(h, len2);
    let (vd, pd) = ndf.vis_pdf_den(V3::new(wo.x, wo.y, co), V3::new(wi.x, wi.y, ci));
    let valid = same_side(wo.z, wi.z) & len2.ge(L::splat(f32::MIN_POSITIVE)) & vd.gt(zero);
    let valid_pdf = valid & oh.gt(zero);
    let dv = d / vd;
    let pdf = d / pd;
    (
        valid,
        dv,
        L::select(valid_pdf, pdf, zero),
        HalfCos { oh, len2 },
    )
}

/// wo·m for m = h/|h|, kept as wo·h and |h|² so that a caller who needs only its square
/// (the conductor's Fresnel) takes no square root.
#[derive(Clone, Copy, Debug)]
pub struct HalfCos<L> {
    pub oh: L,
    pub len2: L,
}

impl<L: Lane> HalfCos<L> {
    /// wo·m = wo·h/|h|.
    #[inline(always)]
    pub fn cos(self) -> L {
        self.oh / self.len2.sqrt()
    }

    /// max(wo·m, 0)² = (wo·h)²/|h|² where wo·h > 0, else 0.
    #[inline(always)]
    pub fn cos2_front(self) -> L {
        L::select(
            self.oh.gt(L::splat(0.0)),
            self.oh * self.oh / self.len2,
            L::splat(0.0),
        )
    }
}

/// The lane form of a distribution, when it has one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NdfLanes {
    Ggx(GgxNdf),
    Beckmann(BeckmannNdf),
}

impl Microfacet {
    /// The lane form for a rough lobe that samples visible normals (GGX; Beckmann with either
    /// Λ); the caller checks that the masking is Smith height-correlated.
    pub fn lanes(&self) -> Option<NdfLanes> {
        if self.sampling != SamplingMode::Visible || self.effectively_smooth() {
            return None;
        }
        let a = AlphaConsts::new(self.alpha_x, self.alpha_y);
        match (self.kind, self.lambda_mode) {
            (DistributionKind::Ggx, _) => Some(NdfLanes::Ggx(GgxNdf(a))),
            (DistributionKind::Beckmann, mode) => Some(NdfLanes::Beckmann(BeckmannNdf(a, mode))),
            _ => None,
        }
    }
}

/// Beckmann D(m) for m = h/|h| from the unnormalised h and `len2` = |h|² (Walter et al. 2007,
/// eq. 25, written in h): with e = ((hx/αx)² + (hy/αy)²)/hz² and r = |h|²/hz² = 1/mz²,
/// D = d_norm exp(−e) r², `d_norm` = 1/(π αx αy). 0 where hz = 0 or r overflows (there
/// exp(−e) = 0: e ≥ r − 1 for α ≤ 1). The exponential is [`exp_nonpositive`] (≤ 1 ulp).
#[inline(always)]
pub fn beckmann_d_h<L: Lane>(inv_ax: f32, inv_ay: f32, d_norm: f32, h: V3<L>, len2: L) -> L {
    let sx = h.x * L::splat(inv_ax);
    let sy = h.y * L::splat(inv_ay);
    let z2 = h.z * h.z;
    let e = (sx * sx + sy * sy) / z2;
    let r = len2 / z2;
    let d = L::splat(d_norm) * (exp_nonpositive(-e) * r) * r;
    // hz = 0 gives r = ∞ (or NaN for h = 0), as does a NaN: one test masks them all.
    L::select(r.lt(L::splat(f32::INFINITY)), d, L::splat(0.0))
}

/// Exact Beckmann Λ for |cos θ| = `c` and s2 = αx²ωx² + αy²ωy² (so a = c/√s2), on lanes:
/// Λ = (exp(−a²)/(a√π) − erfc(a))/2 (Heitz 2014, eq. 80), evaluated as L(a)/a with
/// L = a Λ the piecewise quintic [`beckmann_al`] (no exponential; two divisions, one square
/// root): the error of 1 + Λ (what G1 and G2 see) < 2·10⁻⁷, of Λ itself < 7·10⁻⁷ relative
/// where Λ > 10⁻⁴. 0 where s2 = 0 (the normal) or a ≥ 4 (Λ < 2.3·10⁻¹⁰ there, 1 + Λ = 1 in
/// f32), +∞ at a = 0 (the horizon).
#[inline(always)]
pub fn beckmann_lambda<L: Lane>(c: L, s2: L) -> L {
    let a = c / s2.sqrt();
    // s2 = 0 gives a = ∞ (or NaN at c = 0), NaN gives NaN: neither is < 4, so this one test
    // is the whole mask. The dead lanes' polynomial is garbage (its lookups stay inside the
    // table) and is dropped by the select.
    let live = a.lt(L::splat(4.0));
    L::select(live, beckmann_al(a) / a, L::splat(0.0))
}

/// Walter et al. 2007 eq. 27 as a Λ (pbrt-v3 `BeckmannDistribution::Lambda`) for |cos θ| = `c`
/// and s2 = αx²ωx² + αy²ωy², a = c/√s2: Λ = (1 − 1.259a + 0.396a²)/(3.535a + 2.181a²) for
/// a < 1.6, else 0 (also where s2 = 0, the normal); +∞ at a = 0 (the horizon). On lanes.
#[inline(always)]
pub fn walter_lambda<L: Lane>(c: L, s2: L) -> L {
    let a = c / s2.sqrt();
    // As in [`beckmann_lambda`]: s2 = 0 or NaN fails this one test.
    let live = a.lt(L::splat(1.6));
    let l = (L::splat(1.0) - L::splat(1.259) * a + L::splat(0.396) * a * a)
        / (L::splat(3.535) * a + L::splat(2.181) * a * a);
    L::select(live, l, L::splat(0.0))
}

/// Exact Smith Λ of the (isotropic) Blinn–Phong distribution with exponent `n`, for
/// cos θ = `c` ≥ 0 and sin²θ = `s2` (see the module doc for the derivation).
///
/// Λ is integrated as an excess, never as a difference: from 1 + Λ = (1/c) ∫ max(0, ω·m) D dm,
/// the fully front-facing part gives c (1 − sⁿ⁺²) and c sⁿ⁺² = ∫₀ˢ (n+2) tⁿ · c t dt, so
/// Λ = (1/c) ∫₀ˢ (n+2) tⁿ (A(t) − c t) dt with A the azimuthal mean of max(0, ω·m) (below).
/// A(t) − c t = (s sm/π)·g(r), g(r) = √(1 − r²) − r acos r ≥ 0, sm = √(1 − t²),
/// r = c t / (s sm). The former Λ = partial/c − sⁿ⁺² cancelled for large n (both terms O(1)
/// around c ~ 1/√n, Λ ≪ 1), amplifying 10⁻⁷ differences to ~5%.
///
/// Substituting u = t^{n+1} = sⁿ⁺¹ x (du = (n+1) tⁿ dt), with q = 1 − t/s = −expm1(ln x/(n+1))
/// (ln x from the table `GL16_LN_X`):
/// - sm² = 1 − t² = c² + s² q (2 − q),
/// - 1 − r = (s sm − c t)/(s sm) = s q (2 − q)(c² + s²) / (sm (s sm + c t)),
///
/// all sums of positive terms, so the nodes near x = 1, where tⁿ concentrates for large n and
/// r → 1, keep full relative precision. g is [`blinn_masked_excess`] of 1 − r.
fn blinn_lambda(c: f32, s2: f32, n: f32) -> f32 {
    let s = s2.sqrt().min(1.0);
    if s == 0.0 {
        return 0.0;
    }
    if c == 0.0 {
        return f32::INFINITY;
    }
    let c2 = c * c;
    let ln_s2 = log_sin2(c2, s2);
    let upper = (0.5 * (n + 1.0) * ln_s2).exp();
    if upper == 0.0 {
        return 0.0;
    }
    let mut sum = 0.0;
    for (lx, wgt) in GL16_LN_X.iter().zip(GL16_W.iter()) {
        let q = -expm1(lx / (n + 1.0));
        let q2 = q * (2.0 - q);
        let t = s * (1.0 - q);
        let sm = (c2 + s2 * q2).sqrt();
        let d = (s * q2 * (c2 + s2) / (sm * (s * sm + c * t))).min(1.0);
        sum += wgt * sm * blinn_masked_excess(d);
    }
    (n + 2.0) / (n + 1.0) * upper * (s * FRAC_1_PI) * sum / c
}

/// g(r) = √(1 − r²) − r acos r = sin ψ − ψ cos ψ (r = cos ψ ∈ [0, 1]) from d = 1 − r: the
/// azimuthal mean of max(0, ω·m) minus ω·m's mean, over s sm/π. ψ = atan2(√(d(2 − d)), 1 − d);
/// for ψ < 1 the Taylor series Σₖ (−1)^{k+1} 2k ψ^{2k+1}/(2k+1)! (6 terms, truncation
/// < 4·10⁻¹¹ relative), since sin ψ − ψ cos ψ ≈ ψ³/3 cancels as ψ → 0; the direct form above.
#[inline]
pub fn blinn_masked_excess(d: f32) -> f32 {
    let d = d.clamp(0.0, 1.0);
    let sin_psi = (d * (2.0 - d)).sqrt();
    let cos_psi = 1.0 - d;
    let psi = sin_psi.atan2(cos_psi);
    if psi < 1.0 {
        let p2 = psi * psi;
        let series = 1.0 / 3.0
            + p2 * (-1.0 / 30.0
                + p2 * (1.0 / 840.0
                    + p2 * (-1.0 / 45_360.0 + p2 * (1.0 / 3_991_680.0 - p2 / 518_918_400.0))));
        psi * p2 * series
    } else {
        sin_psi - psi * cos_psi
    }
}

/// ln sin²θ from cos²θ = `c2` and sin²θ = `s2` of a (nearly) unit vector, normalised by
/// c2 + s2 and taken from the smaller of the two, so it keeps relative precision at both ends:
/// sⁿ⁺¹ = exp((n+1)/2 · ln sin²θ) does not amplify the rounding of sin θ near 1 by n.
#[inline]
pub fn log_sin2(c2: f32, s2: f32) -> f32 {
    let n2 = c2 + s2;
    if s2 < c2 {
        (s2 / n2).ln()
    } else {
        (-c2 / n2).ln_1p()
    }
}

/// ln cos²θ from cos²θ = `c2` and sin²θ = `s2` (the mirror of [`log_sin2`]).
#[inline]
pub fn log_cos2(c2: f32, s2: f32) -> f32 {
    let n2 = c2 + s2;
    if c2 < s2 {
        (c2 / n2).ln()
    } else {
        (-s2 / n2).ln_1p()
    }
}

/// ln cosⁿθm = (n/2) ln cos²θm from the components (s2 = mx² + my², z2 = mz²): for large n
/// (n = 2·10⁶ at α = 10⁻³) `mz.powf(n)` turns the 6·10⁻⁸ rounding of an f32 mz near 1 into a
/// 12% error of D; the components keep sin²θm to full relative precision. 0 for n = 0.
#[inline]
pub fn blinn_log_cos_pow(n: f32, s2: f32, z2: f32) -> f32 {
    if n == 0.0 {
        0.0
    } else {
        0.5 * n * log_cos2(z2, s2)
    }
}

/// Visible-normal sampling for GGX: the distribution of Heitz 2018 (JCGT 7(4)), drawn with the
/// spherical-cap mapping of Dupuy & Benyoub 2023, "Sampling Visible GGX Normals with Spherical
/// Caps" (CGF 42(8), listing 3). In the stretched space (unit width) a direction c is drawn
/// uniformly on the cap of the unit sphere with c_z ≥ −wh_z and h = c + wh is the visible normal:
/// z = (1 − u.x)(1 + wh_z) − wh_z, φ = 2π u.y, c = (sinθ cos φ, sinθ sin φ, z).
///
/// Written without cancellation: z itself is never formed; sin²θ = (1 − z)(1 + z) with
/// 1 − z = u.x (1 + wh_z) and 1 + z = (1 − wh_z) + (1 − u.x)(1 + wh_z), where
/// 1 − wh_z = (wh_x² + wh_y²)/(1 + wh_z), and h_z = z + wh_z = (1 − u.x)(1 + wh_z). Heitz's disk
/// form pz = √(1 − px² − py²) instead loses all precision at the rim (u.x → 1). The mapping from
/// u differs from Heitz's; the distribution of h is the same.
fn sample_ggx_vndf(w: Vec3, ax: f32, ay: f32, u: Vec2) -> Vec3 {
    let mut wh = Vec3::new(ax * w.x, ay * w.y, w.z).normalize();
    if wh.z < 0.0 {
        wh = -wh;
    }
    let one_plus_whz = 1.0 + wh.z;
    let one_minus_whz = (wh.x * wh.x + wh.y * wh.y) / one_plus_whz;
    let one_minus_z = u.x * one_plus_whz;
    let hz = (1.0 - u.x) * one_plus_whz;
    let one_plus_z = one_minus_whz + hz;
    let sin_t = (one_minus_z * one_plus_z).max(0.0).sqrt();
    let (sp, cp) = (2.0 * PI * u.y).sin_cos();
    let h = Vec3::new(sin_t * cp + wh.x, sin_t * sp + wh.y, hz);
    Vec3::new(ax * h.x, ay * h.y, h.z.max(1e-6)).normalize()
}

/// Relative CDF residual at which the Newton–bisection of [`beckmann_sample11`] stops.
const BECKMANN_SAMPLE_TOLERANCE: f32 = 1e-5;

/// Jakob 2014 visible-slope sampling for the unit-width Beckmann distribution, with the robust
/// Newton–bisection inversion of pbrt-v3 `BeckmannSample11`, reformulated for precision at both
/// ends of u:
///
/// - The unknown is not b = erf(x_m) but β = 1 + b for the lower half (x_m ≤ 0) and
///   γ = 1 − b = erfc(x_m) for the upper half: near b = ±1 one ulp of b (6·10⁻⁸, 1.2·10⁻⁷ for
///   β near 2) is a large part of 1 ± b, where erf⁻¹ is steep; β and γ keep relative precision
///   and the slope is `erf_inv_1p(β)` or `−erf_inv_1p(γ)`. The half is chosen by u against
///   C(β = 1) = N (1 + k); both halves converge to the same root, so the choice is no decision.
/// - With k = tanθ/√π, x = erf⁻¹(b) and N = 1 / (1 + erf(cot θ) + k exp(−cot²θ)), the CDF is
///   C = N (β + k exp(−x²)) (Jakob 2014's visible-slope CDF) and its complement
///   1 − C = N ((γ − γc) + k exp(−x²) expm1((x − cot θ)(x + cot θ))), γc = erfc(cot θ), a form
///   without the difference exp(−cot²θ) − exp(−x²). dC/dβ = d(1 − C)/dγ = N (1 − x tanθ).
/// - pbrt's initial guess b = c − (1 + c)(1 − u)^fit becomes β = −(1 + c)·expm1(fit·ln(1 − u))
///   and γ = γc + (1 + c)(1 − u)^fit.
/// - The iteration stops at a *relative* residual (|C − u| < 10⁻⁵ u, |(1 − C) − (1 − u)| <
///   10⁻⁵ (1 − u)), not pbrt's absolute 10⁻⁵, which for u ≲ 10⁻⁴ stopped far from the root.
fn beckmann_sample11(cos_i: f32, u1: f32, u2: f32) -> Vec2 {
    if cos_i > 0.9999 {
        let r = (-(-u1).ln_1p()).sqrt();
        let (sp, cp) = (2.0 * PI * u2).sin_cos();
        return Vec2::new(r * cp, r * sp);
    }
    let sin_i = (1.0 - cos_i * cos_i).max(0.0).sqrt();
    let tan_i = sin_i / cos_i;
    let cot_i = 1.0 / tan_i;
    let gamma_c = erfc(cot_i);
    let beta_c = 2.0 - gamma_c;
    let k = tan_i / PI.sqrt();
    let normalization = 1.0 / (beta_c + k * (-cot_i * cot_i).exp());
    let sample_x = u1.max(1e-6);
    let theta_i = cos_i.acos();
    let fit = 1.0 + theta_i * (-0.876 + theta_i * (0.4265 - 0.0594 * theta_i));
    let upper = sample_x > normalization * (1.0 + k);
    // The goal (u or 1 − u), the bracket and the initial guess of the unknown (β or γ).
    let (goal, mut lo, mut hi, mut v) = if upper {
        let t = 1.0 - sample_x;
        (t, gamma_c, 1.0, gamma_c + beta_c * t.powf(fit))
    } else {
        let g = -beta_c * expm1(fit * (-sample_x).ln_1p());
        (sample_x, 0.0, 1.0, g)
    };
    for _ in 0..9 {
        if !(v >= lo && v <= hi) {
            v = 0.5 * (lo + hi);
        }
        let (x, value) = beckmann_cdf_residual(v, upper, goal, k, cot_i, gamma_c, normalization);
        if value.abs() < BECKMANN_SAMPLE_TOLERANCE * goal {
            break;
        }
        if value > 0.0 {
            hi = v;
        } else {
            lo = v;
        }
        v -= value / (normalization * (1.0 - x * tan_i));
    }
    let x = if upper { -erf_inv_1p(v) } else { erf_inv_1p(v) };
    Vec2::new(x, erf_inv(2.0 * u2.max(1e-6) - 1.0))
}

/// The slope x and the residual of [`beckmann_sample11`]'s CDF for the unknown `v` (β for the
/// lower half, γ for the upper): C(β) − u or (1 − C(γ)) − (1 − u).
#[inline]
fn beckmann_cdf_residual(
    v: f32,
    upper: bool,
    goal: f32,
    k: f32,
    cot_i: f32,
    gamma_c: f32,
    normalization: f32,
) -> (f32, f32) {
    if upper {
        let x = -erf_inv_1p(v);
        let tail = k * (-x * x).exp() * expm1((x - cot_i) * (x + cot_i));
        (x, normalization * ((v - gamma_c) + tail) - goal)
    } else {
        let x = erf_inv_1p(v);
        (x, normalization * (v + k * (-x * x).exp()) - goal)
    }
}

/// Beckmann visible-normal sampling by stretching (Heitz & d'Eon 2014, §4).
fn sample_beckmann_vndf(w: Vec3, ax: f32, ay: f32, u: Vec2) -> Vec3 {
    let mut ws = Vec3::new(ax * w.x, ay * w.y, w.z).normalize();
    if ws.z < 0.0 {
        ws = -ws;
    }
    let s2 = sin2_theta(ws);
    let (cos_phi, sin_phi) = if s2 > 0.0 {
        let s = s2.sqrt();
        (ws.x / s, ws.y / s)
    } else {
        (1.0, 0.0)
    };
    let slope = beckmann_sample11(ws.z, u.x, u.y);
    let sx = cos_phi * slope.x - sin_phi * slope.y;
    let sy = sin_phi * slope.x + cos_phi * slope.y;
    Vec3::new(-sx * ax, -sy * ay, 1.0).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ggx_lambda_matches_textbook_form() {
        let mf = Microfacet::new(DistributionKind::Ggx, 0.3, 0.3);
        for c in [0.1_f32, 0.5, 0.9] {
            let w = Vec3::new((1.0 - c * c).sqrt(), 0.0, c);
            let t2 = (1.0 - c * c) / (c * c);
            let naive = 0.5 * ((1.0 + 0.09 * t2).sqrt() - 1.0);
            // f32 rounding: O(1) values through a few operations, ε = 6e-8 each: Λ ≲ 1 by the
            // stable and the naive form (≲ 10 ulps).
            assert!((mf.lambda(w) - naive).abs() < 1e-6);
        }
    }

    #[test]
    fn blinn_walter_equals_beckmann_walter() {
        let a = 0.4;
        let b = Microfacet::new(DistributionKind::Blinn, a, a).with_lambda(LambdaMode::Walter);
        let k = Microfacet::new(DistributionKind::Beckmann, a, a).with_lambda(LambdaMode::Walter);
        let w = Vec3::new(0.8, 0.0, 0.6);
        assert_eq!(b.lambda(w), k.lambda(w));
    }

    #[test]
    fn beckmann_exact_close_to_walter_fit() {
        // Walter et al. report the fit within ~1% of the exact G1.
        let mf = Microfacet::new(DistributionKind::Beckmann, 0.5, 0.5);
        let wf = mf.with_lambda(LambdaMode::Walter);
        for c in [0.05_f32, 0.2, 0.5, 0.8] {
            let w = Vec3::new((1.0 - c * c).sqrt(), 0.0, c);
            // Walter's rational Λ is an approximation of Beckmann's, stated within ~1% of G1 (Walter
            // et al. 2007 eq. 27): the bound is that 1%.
            assert!((mf.g1(w) - wf.g1(w)).abs() < 0.01, "c {c}");
        }
    }

    #[test]
    fn beckmann_sample11_converges_relatively_at_both_ends() {
        // The slope's CDF at the returned root, C = N (erfc(−x) + tanθ/√π exp(−x²)), evaluated
        // in f64 from the f32 erfc (relative error 1.2e-7): the 1e-5 stopping test plus the
        // erf⁻¹ fit (4e-7 relative in x, so ~2x²·4e-7 ≈ 1e-5 in erfc at |x| ≈ 3.5) bound the
        // relative residual well below 1e-4. pbrt's absolute test left 10% at u = 1e-4.
        for cos_i in [0.05_f32, 0.3, 0.7, 0.95, 0.99] {
            let sin_i = (1.0 - cos_i * cos_i).sqrt();
            let tan_i = f64::from(sin_i / cos_i);
            let cot_i = 1.0 / tan_i;
            let k = tan_i / std::f64::consts::PI.sqrt();
            let norm = 1.0 / (f64::from(2.0 - erfc(cot_i as f32)) + k * (-cot_i * cot_i).exp());
            for u in [2e-6_f32, 1e-5, 1e-4, 1e-3, 0.1, 0.5, 0.9] {
                let x = f64::from(beckmann_sample11(cos_i, u, 0.5).x);
                let cdf = norm * (f64::from(erfc(-x as f32)) + k * (-x * x).exp());
                let rel = (cdf - f64::from(u)).abs() / f64::from(u);
                assert!(
                    rel < 1e-4,
                    "cos {cos_i} u {u}: C = {cdf}, relative residual {rel}"
                );
            }
            // The upper tail by the complement 1 − C = N (erfc(x) − erfc(cot θ) − k (exp(−x²)
            // − exp(−cot²θ))), where x ≪ cot θ (no cancellation in the check itself).
            if cos_i > 0.9 {
                for t in [1e-6_f32, 1e-5, 1e-4, 1e-2] {
                    let x = f64::from(beckmann_sample11(cos_i, 1.0 - t, 0.5).x);
                    let t = f64::from(1.0 - (1.0 - t));
                    let cc = norm
                        * (f64::from(erfc(x as f32))
                            - f64::from(erfc(cot_i as f32))
                            - k * ((-x * x).exp() - (-cot_i * cot_i).exp()));
                    let rel = (cc - t).abs() / t;
                    assert!(
                        rel < 1e-4,
                        "cos {cos_i} 1 − u {t}: 1 − C = {cc}, relative {rel}"
                    );
                }
            }
        }
    }

    #[test]
    fn smooth_threshold() {
        assert!(Microfacet::new(DistributionKind::Ggx, 0.0, 0.0).effectively_smooth());
        assert!(Microfacet::new(DistributionKind::Ggx, 9e-4, 1e-7).effectively_smooth());
        let m = Microfacet::new(DistributionKind::Ggx, 0.3, 0.0);
        assert!(!m.effectively_smooth());
        assert_eq!(m.alpha_y, MIN_ALPHA);
    }
}
