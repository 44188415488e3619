//! Smooth and rough conductors, and the named metal presets. Twin: `shaders/brdf/conductor.wgsl`.
//!
//! Rough: f = F(wo·m) D(m) G(wo, wi) / (4 cos θo cos θi) (Torrance & Sparrow 1967; Cook &
//! Torrance 1982; Walter et al. 2007 eq. 20), sampled through the distribution's sampler
//! (visible normals by default). Smooth (max α < `SMOOTH_ALPHA`): a delta mirror with
//! weight F(cos θo). Optional Kulla–Conty compensation (see `multiscatter`): the lobe is then a
//! mixture, sampled with probability 1 − E(μo) from the cosine-weighted hemisphere. Two-sided.
//!
//! Metal presets: RGB (η, k) of Tungsten's `ComplexIorData.hpp` (B. Bitterli), computed from the
//! spectral data shipped with Mitsuba 0.5 (Palik, *Handbook of Optical Constants of Solids*,
//! 1985) by integrating n(λ), k(λ) against the CIE 1931 matching functions and converting XYZ to
//! linear sRGB. Fe and Ti are not in that table: their rows were computed here by the same
//! method from Johnson & Christy 1974, "Optical constants of transition metals", Phys. Rev. B 9,
//! 5056 (via the refractiveindex.info database).

use crate::bsdf::{FLAG_DELTA, FLAG_REFLECTION, Sample, UpperBxdf};
use crate::fresnel::{
    FresnelMode, conductor_fresnel_consts, f0_conductor, fresnel_conductor,
    fresnel_conductor_real_c2, fresnel_schlick,
};
use crate::lane::{Lane, V3};
use crate::masking::Masking;
use crate::microfacet::{BeckmannNdf, GgxNdf, LaneNdf, Microfacet, NdfLanes, reflection_lanes};
use crate::multiscatter::{EnergyCurve, fresnel_average, multiscatter_eval};
use crate::reflection::{reflection_dg, reflection_pdf_m, reflection_sample};
use crate::sampling::{cosine_hemisphere_pdf, square_to_cosine_hemisphere};
use glam::{Vec2, Vec3};

/// A named metal: (symbol, η, k) per linear-sRGB channel.
pub type MetalPreset = (&'static str, [f32; 3], [f32; 3]);

/// Measured metals (see the module doc for the source of each row).
pub const METALS: &[MetalPreset] = &[
    (
        "Ag",
        [0.155_264_65, 0.116_723_3, 0.138_380_7],
        [4.828_343_3, 3.122_246, 2.146_950_4],
    ),
    (
        "Al",
        [1.657_46, 0.880_369, 0.521_228_7],
        [9.223_869, 6.269_523, 4.837_001],
    ),
    (
        "Au",
        [0.143_118_96, 0.374_957, 1.442_478_6],
        [3.983_160_5, 2.385_720_7, 1.603_215_3],
    ),
    (
        "Cr",
        [4.369_683, 2.916_702_5, 1.654_700_5],
        [5.206_434, 4.231_364_5, 3.754_946_7],
    ),
    (
        "Cu",
        [0.200_437_7, 0.924_033_4, 1.102_212],
        [3.912_948_5, 2.452_847_7, 2.142_188],
    ),
    (
        "Fe",
        [3.514_425_4, 2.769_887_7, 2.301_831_5],
        [3.695_039_3, 2.786_116_8, 2.493_029_6],
    ),
    (
        "Ni",
        [2.367_275_4, 1.663_358_3, 1.467_055_4],
        [4.498_833, 3.050_164_4, 2.345_427_5],
    ),
    (
        "Ti",
        [3.275_416_6, 2.379_773_4, 2.024_745_2],
        [4.572_43, 3.224_522_4, 2.727_741],
    ),
    (
        "W",
        [4.370_703, 3.300_297_2, 2.998_266_7],
        [3.500_678, 2.604_865_3, 2.273_193],
    ),
];

/// Looks up a metal preset by symbol (case-sensitive, as in the periodic table).
pub fn metal(name: &str) -> Option<(Vec3, Vec3)> {
    METALS
        .iter()
        .find(|(n, _, _)| *n == name)
        .map(|(_, e, k)| (Vec3::from_array(*e), Vec3::from_array(*k)))
}

/// How a conductor computes F.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ConductorFresnel {
    /// Exact, with relative complex IOR η + ik per channel.
    Exact { eta: Vec3, k: Vec3 },
    /// Schlick with the given normal-incidence reflectance.
    Schlick { f0: Vec3 },
    /// F = 1.
    None,
}

impl ConductorFresnel {
    /// F at incidence cosine `c`.
    #[inline]
    pub fn eval(&self, c: f32) -> Vec3 {
        match *self {
            ConductorFresnel::Exact { eta, k } => fresnel_conductor(c, eta, k),
            ConductorFresnel::Schlick { f0 } => fresnel_schlick(f0, c),
            ConductorFresnel::None => Vec3::ONE,
        }
    }

    /// The mode tag.
    pub fn mode(&self) -> FresnelMode {
        match self {
            ConductorFresnel::Exact { .. } => FresnelMode::Exact,
            ConductorFresnel::Schlick { .. } => FresnelMode::Schlick,
            ConductorFresnel::None => FresnelMode::None,
        }
    }

    /// Normal-incidence reflectance.
    pub fn f0(&self) -> Vec3 {
        match *self {
            ConductorFresnel::Exact { eta, k } => f0_conductor(eta, k),
            ConductorFresnel::Schlick { f0 } => f0,
            ConductorFresnel::None => Vec3::ONE,
        }
    }
}

/// A conductor Fresnel term as per-material constants, evaluated on lanes: the same
/// arithmetic as [`ConductorFresnel::eval`] (bit-identical per lane).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FresnelConsts {
    /// (η² − k², 4η²k²) per channel, see [`conductor_fresnel_consts`].
    Exact {
        a_re: [f32; 3],
        b4: [f32; 3],
    },
    Schlick {
        f0: [f32; 3],
    },
    One,
}

impl FresnelConsts {
    /// The constants of `f`.
    pub fn new(f: &ConductorFresnel) -> Self {
        match *f {
            ConductorFresnel::Exact { eta, k } => {
                let c = [0, 1, 2].map(|i| conductor_fresnel_consts(eta[i], k[i]));
                FresnelConsts::Exact {
                    a_re: c.map(|x| x.0),
                    b4: c.map(|x| x.1),
                }
            }
            ConductorFresnel::Schlick { f0 } => FresnelConsts::Schlick { f0: f0.to_array() },
            ConductorFresnel::None => FresnelConsts::One,
        }
    }

    /// F at the squared incidence cosine `c2` = max(cos θ, 0)² (lanes): the exact form needs
    /// only c² ([`fresnel_conductor_real_c2`]), Schlick takes the root.
    #[inline(always)]
    pub fn eval_cos2<L: Lane>(&self, c2: L) -> V3<L> {
        match *self {
            FresnelConsts::Exact { a_re, b4 } => V3::new(
                fresnel_conductor_real_c2(c2, a_re[0], b4[0]),
                fresnel_conductor_real_c2(c2, a_re[1], b4[1]),
                fresnel_conductor_real_c2(c2, a_re[2], b4[2]),
            ),
            FresnelConsts::Schlick { f0 } => {
                let m = (L::splat(1.0) - c2.clamp(0.0, 1.0).sqrt()).clamp(0.0, 1.0);
                let m2 = m * m;
                let w = m2 * m2 * m;
                let ch = |f: f32| L::splat(f) + L::splat(1.0 - f) * w;
                V3::new(ch(f0[0]), ch(f0[1]), ch(f0[2]))
            }
            FresnelConsts::One => V3::splat([1.0; 3]),
        }
    }
}

/// The fused eval + pdf kernel of a rough conductor with Smith height-correlated masking and
/// visible-normal sampling for a distribution `N` ([`GgxNdf`] or [`BeckmannNdf`]): one
/// definition for the scalar path (`f32`) and the batch path (`F32s`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoughConductor<N> {
    pub ndf: N,
    pub fresnel: FresnelConsts,
}

/// The GGX conductor kernel.
pub type GgxConductor = RoughConductor<GgxNdf>;

impl<N: LaneNdf> RoughConductor<N> {
    /// Fused f(wo, wi) and the visible-normal pdf, two-sided (each pair is mirrored to the
    /// upper hemisphere; x, y are unchanged by the mirror). With h = wo + wi (unnormalised),
    /// c_o = |cos θo|, c_i = |cos θi| and (Vd, Pd) of [`LaneNdf::vis_pdf_den`]:
    ///
    /// ```text
    /// f   = F(wo·h/|h|) D(h) / Vd,   1/Vd = G2/(4 c_o c_i)
    /// pdf = D / Pd,                  1/Pd = G1(wo)/(4 c_o)
    /// ```
    ///
    /// (Walter et al. 2007 eqs. 14 and 20; Heitz 2018 eq. 3 for the visible-normal pdf, where
    /// the |wo·m| of D_wo cancels the Jacobian 1/(4 wo·m)). For GGX, Vd = 2(ℓo c_i + ℓi c_o)
    /// and Pd = 2(c_o + ℓo). Both 0 for pairs on opposite sides or on the horizon; the pdf also
    /// 0 where wo·h ≤ 0.
    #[inline(always)]
    pub fn eval_pdf<L: Lane>(&self, wo: V3<L>, wi: V3<L>) -> (V3<L>, L) {
        let (valid, dv, pdf, cos) = reflection_lanes(&self.ndf, wo, wi);
        let fr = self.fresnel.eval_cos2(cos.cos2_front());
        let f = V3::new(fr.x * dv, fr.y * dv, fr.z * dv);
        (V3::select(valid, f, V3::splat([0.0; 3])), pdf)
    }
}

/// The lane kernel of a conductor, when it has one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ConductorLanes {
    Ggx(RoughConductor<GgxNdf>),
    Beckmann(RoughConductor<BeckmannNdf>),
}

impl ConductorLanes {
    /// The kernel of a rough conductor with Smith correlated masking, visible-normal sampling
    /// and a distribution with a lane form ([`Microfacet::lanes`]).
    pub fn new(mf: &Microfacet, masking: Masking, fresnel: &ConductorFresnel) -> Option<Self> {
        if masking != Masking::SmithCorrelated {
            return None;
        }
        let fresnel = FresnelConsts::new(fresnel);
        Some(match mf.lanes()? {
            NdfLanes::Ggx(ndf) => ConductorLanes::Ggx(RoughConductor { ndf, fresnel }),
            NdfLanes::Beckmann(ndf) => ConductorLanes::Beckmann(RoughConductor { ndf, fresnel }),
        })
    }

    /// The kernel on one lane.
    #[inline]
    pub fn eval_pdf(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        let (wo, wi) = (V3::from_vec3(wo), V3::from_vec3(wi));
        let (f, p) = match self {
            ConductorLanes::Ggx(k) => k.eval_pdf(wo, wi),
            ConductorLanes::Beckmann(k) => k.eval_pdf(wo, wi),
        };
        (f.to_vec3(), p)
    }
}

/// Energy compensation data of a conductor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Compensation {
    pub curve: EnergyCurve,
    /// F_ms of Kulla & Conty.
    pub fms: Vec3,
}

/// A smooth or rough conductor.
#[derive(Clone, Debug, PartialEq)]
pub struct Conductor {
    pub mf: Microfacet,
    pub masking: Masking,
    pub fresnel: ConductorFresnel,
    /// Kulla–Conty compensation, when enabled and the lobe is rough.
    pub ms: Option<Compensation>,
    /// The fused lane kernel (rough GGX or Beckmann with Smith correlated masking and
    /// visible-normal sampling), derived from the fields above by [`Conductor::new`].
    pub lanes: Option<ConductorLanes>,
}

impl Conductor {
    /// Builds a conductor; `curve` is the F = 1 energy curve when multiscatter is on.
    pub fn new(
        mf: Microfacet,
        masking: Masking,
        fresnel: ConductorFresnel,
        curve: Option<EnergyCurve>,
    ) -> Self {
        let ms = curve.filter(|_| !mf.effectively_smooth()).map(|curve| {
            let f_avg = fresnel_average(|c| fresnel.eval(c));
            Compensation {
                curve,
                fms: crate::multiscatter::f_ms(f_avg, curve.e_avg),
            }
        });
        Self {
            lanes: ConductorLanes::new(&mf, masking, &fresnel),
            mf,
            masking,
            fresnel,
            ms,
        }
    }

    /// Probability of sampling the compensation lobe at μo.
    #[inline]
    fn ms_prob(&self, mu_o: f32) -> f32 {
        self.ms
            .map_or(0.0, |c| (1.0 - c.curve.eval(mu_o)).clamp(0.0, 1.0))
    }

    /// Fused f and pdf of the rough lobes (specular + compensation) for directions already in
    /// the upper hemisphere.
    fn lobes_eval_pdf(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        let (mut f, spec) = match &self.lanes {
            Some(k) => k.eval_pdf(wo, wi),
            None => match reflection_dg(&self.mf, self.masking, wo, wi) {
                Some((dg, m)) => (
                    self.fresnel.eval(wo.dot(m)) * dg,
                    reflection_pdf_m(&self.mf, wo, m),
                ),
                None => return (Vec3::ZERO, 0.0),
            },
        };
        let Some(c) = &self.ms else {
            return (f, spec);
        };
        f += multiscatter_eval(&c.curve, c.fms, wo.z, wi.z);
        let p = self.ms_prob(wo.z);
        let pdf = if p > 0.0 {
            (1.0 - p) * spec + p * cosine_hemisphere_pdf(wi.z)
        } else {
            spec
        };
        (f, pdf)
    }
}

impl UpperBxdf for Conductor {
    fn eval_upper(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        self.eval_pdf_upper(wo, wi).0
    }

    #[inline]
    fn eval_pdf_upper(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        if self.mf.effectively_smooth() {
            return (Vec3::ZERO, 0.0);
        }
        self.lobes_eval_pdf(wo, wi)
    }

    fn sample_upper(&self, wo_up: Vec3, uc: f32, u: Vec2) -> Option<Sample> {
        if self.mf.effectively_smooth() {
            let wi = Vec3::new(-wo_up.x, -wo_up.y, wo_up.z);
            let fr = self.fresnel.eval(wo_up.z);
            return Some(Sample {
                wi,
                f: fr / wo_up.z,
                pdf: 1.0,
                weight: fr,
                flags: FLAG_REFLECTION | FLAG_DELTA,
            });
        }
        let p = self.ms_prob(wo_up.z);
        let wi = if uc < p {
            square_to_cosine_hemisphere(u)
        } else {
            reflection_sample(&self.mf, wo_up, u)?
        };
        if wi.z <= 0.0 {
            return None;
        }
        let (f, pdf) = self.lobes_eval_pdf(wo_up, wi);
        Sample::new(wi, f, pdf, FLAG_REFLECTION)
    }

    fn pdf_upper(&self, wo: Vec3, wi: Vec3) -> f32 {
        self.eval_pdf_upper(wo, wi).1
    }
}
