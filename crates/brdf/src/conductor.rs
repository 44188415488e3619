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
use crate::fresnel::{FresnelMode, f0_conductor, fresnel_conductor, fresnel_schlick};
use crate::masking::Masking;
use crate::microfacet::Microfacet;
use crate::multiscatter::{EnergyCurve, fresnel_average, multiscatter_eval};
use crate::reflection::{reflection_dg, reflection_pdf, reflection_sample};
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

    /// The rough lobes (specular + compensation) for upper-hemisphere directions.
    fn eval_lobes(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        let mut f = match reflection_dg(&self.mf, self.masking, wo, wi) {
            Some((dg, m)) => self.fresnel.eval(wo.dot(m)) * dg,
            None => return Vec3::ZERO,
        };
        if let Some(c) = &self.ms {
            f += multiscatter_eval(&c.curve, c.fms, wo.z, wi.z);
        }
        f
    }

    /// The rough lobes' pdf for upper-hemisphere directions.
    fn pdf_lobes(&self, wo: Vec3, wi: Vec3) -> f32 {
        let p = self.ms_prob(wo.z);
        let spec = reflection_pdf(&self.mf, wo, wi);
        if p > 0.0 {
            (1.0 - p) * spec + p * cosine_hemisphere_pdf(wi.z)
        } else {
            spec
        }
    }
}

impl UpperBxdf for Conductor {
    fn eval_upper(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if self.mf.effectively_smooth() {
            return Vec3::ZERO;
        }
        self.eval_lobes(wo, wi)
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
        let f = self.eval_lobes(wo_up, wi);
        let pdf = self.pdf_lobes(wo_up, wi);
        Sample::new(wi, f, pdf, FLAG_REFLECTION)
    }

    fn pdf_upper(&self, wo: Vec3, wi: Vec3) -> f32 {
        if self.mf.effectively_smooth() {
            return 0.0;
        }
        self.pdf_lobes(wo, wi)
    }
}
