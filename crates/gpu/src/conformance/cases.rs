//! Conformance case generation: the model families, random materials of each family, the
//! stability sweep over (α, cos θo), and the records (wo, wi, uc, u) aimed at lobes, grazing
//! angles and special cosines.

use super::Options;
use crate::kernel::Record;
use glam::Vec3;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use rayon::prelude::*;
use specula_brdf::Bsdf;
use specula_brdf::fresnel::FresnelMode;
use specula_brdf::gpu_layout::GpuMaterial;
use specula_brdf::masking::Masking;
use specula_brdf::material::{BsdfKind, MaterialDesc};
use specula_brdf::microfacet::{DistributionKind, LambdaMode, SamplingMode};

/// The α values of the stability sweep.
pub const SWEEP_ALPHAS: [f32; 9] = [0.0, 1e-7, 1e-4, 1e-3, 0.01, 0.1, 0.5, 1.0, 2.0];
/// The |cos θo| values of the stability sweep.
pub const SWEEP_COS: [f32; 6] = [0.0, 1e-7, 1e-4, 1e-2, 0.5, 1.0];

/// A material family: one row of the table and one heatmap of the chart.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Model {
    pub name: &'static str,
    pub bsdf: BsdfKind,
    pub distribution: DistributionKind,
}

/// The models checked by [`super::run`].
pub const MODELS: [Model; 11] = [
    Model {
        name: "diffuse",
        bsdf: BsdfKind::Diffuse,
        distribution: DistributionKind::Ggx,
    },
    Model {
        name: "oren_nayar",
        bsdf: BsdfKind::OrenNayar,
        distribution: DistributionKind::Ggx,
    },
    Model {
        name: "conductor/ggx",
        bsdf: BsdfKind::Conductor,
        distribution: DistributionKind::Ggx,
    },
    Model {
        name: "conductor/beckmann",
        bsdf: BsdfKind::Conductor,
        distribution: DistributionKind::Beckmann,
    },
    Model {
        name: "conductor/blinn",
        bsdf: BsdfKind::Conductor,
        distribution: DistributionKind::Blinn,
    },
    Model {
        name: "dielectric/ggx",
        bsdf: BsdfKind::Dielectric,
        distribution: DistributionKind::Ggx,
    },
    Model {
        name: "dielectric/beckmann",
        bsdf: BsdfKind::Dielectric,
        distribution: DistributionKind::Beckmann,
    },
    Model {
        name: "dielectric/blinn",
        bsdf: BsdfKind::Dielectric,
        distribution: DistributionKind::Blinn,
    },
    Model {
        name: "plastic/ggx",
        bsdf: BsdfKind::Plastic,
        distribution: DistributionKind::Ggx,
    },
    Model {
        name: "plastic/beckmann",
        bsdf: BsdfKind::Plastic,
        distribution: DistributionKind::Beckmann,
    },
    Model {
        name: "plastic/blinn",
        bsdf: BsdfKind::Plastic,
        distribution: DistributionKind::Blinn,
    },
];

fn log_uniform(rng: &mut Pcg64, lo: f32, hi: f32) -> f32 {
    (rng.gen_range(lo.ln()..hi.ln())).exp()
}

/// A random material of the model's family.
fn random_desc(model: &Model, rng: &mut Pcg64, alpha: Option<f32>) -> MaterialDesc {
    let mut d = MaterialDesc {
        bsdf: model.bsdf,
        distribution: model.distribution,
        ..MaterialDesc::default()
    };
    let a = alpha.unwrap_or_else(|| {
        if rng.gen_bool(0.15) {
            SWEEP_ALPHAS[rng.gen_range(0..SWEEP_ALPHAS.len())]
        } else {
            log_uniform(rng, 1e-3, 2.0)
        }
    });
    let ay =
        if alpha.is_none() && model.distribution != DistributionKind::Blinn && rng.gen_bool(0.3) {
            log_uniform(rng, 1e-5, 2.0)
        } else {
            a
        };
    d.alpha = [a, ay];
    d.masking = [
        Masking::SmithCorrelated,
        Masking::SmithSeparable,
        Masking::VCavity,
    ][rng.gen_range(0..3)];
    d.fresnel = [FresnelMode::Exact, FresnelMode::Schlick, FresnelMode::None][rng.gen_range(0..3)];
    d.lambda = if rng.gen_bool(0.3) {
        LambdaMode::Walter
    } else {
        LambdaMode::Exact
    };
    d.sampling = if rng.gen_bool(0.3) {
        SamplingMode::Full
    } else {
        SamplingMode::Visible
    };
    let rgb = |rng: &mut Pcg64| {
        [
            rng.gen_range(0.0..1.0),
            rng.gen_range(0.0..1.0),
            rng.gen_range(0.0..1.0),
        ]
    };
    match model.bsdf {
        BsdfKind::Diffuse => d.reflectance = Some(rgb(rng)),
        BsdfKind::OrenNayar => {
            d.reflectance = Some(rgb(rng));
            d.sigma = alpha.map_or_else(
                || rng.gen_range(0.0..1.5),
                |a| a.min(specula_brdf::material::SIGMA_MAX),
            );
        }
        BsdfKind::Conductor => {
            match rng.gen_range(0..3) {
                0 => {
                    let names = ["Ag", "Al", "Au", "Cr", "Cu", "Fe", "Ni", "Ti", "W"];
                    d.metal = Some(names[rng.gen_range(0..names.len())].to_string());
                }
                1 => {
                    d.eta = Some([
                        rng.gen_range(0.05..4.0),
                        rng.gen_range(0.05..4.0),
                        rng.gen_range(0.05..4.0),
                    ]);
                    d.k = Some([
                        rng.gen_range(0.0..8.0),
                        rng.gen_range(0.0..8.0),
                        rng.gen_range(0.0..8.0),
                    ]);
                }
                _ => {}
            }
            if d.fresnel == FresnelMode::Schlick && d.metal.is_none() && d.eta.is_none() {
                d.reflectance = Some(rgb(rng));
            }
            d.multiscatter = rng.gen_bool(0.4);
        }
        BsdfKind::Dielectric => {
            let (int, ext) = match rng.gen_range(0..6) {
                0 => (1.0, 1.0),
                1 => (1.5, 1.0),
                2 => (1.0, 1.5),
                3 => (1.33, 1.0),
                4 => (2.4, 1.0),
                _ => (rng.gen_range(1.0..3.0), rng.gen_range(1.0..3.0)),
            };
            d.int_ior = int;
            d.ext_ior = ext;
        }
        BsdfKind::Plastic => {
            d.reflectance = Some(rgb(rng));
            d.int_ior = rng.gen_range(1.1..2.5);
        }
    }
    d
}

/// A unit direction with the given cos θ and a random azimuth (computed in f64).
fn dir_with_cos(rng: &mut Pcg64, c: f64) -> [f32; 3] {
    let phi = rng.gen_range(0.0..std::f64::consts::TAU);
    let s = (1.0 - c * c).max(0.0).sqrt();
    [(s * phi.cos()) as f32, (s * phi.sin()) as f32, c as f32]
}

fn special_dir(rng: &mut Pcg64) -> [f32; 3] {
    let c = SPECIAL_COS[rng.gen_range(0..SPECIAL_COS.len())];
    dir_with_cos(rng, c)
}

fn uniform_dir(rng: &mut Pcg64) -> [f32; 3] {
    let c = rng.gen_range(-1.0..1.0);
    dir_with_cos(rng, c)
}

/// A direction near the mirror or the refracted direction of wo (so sharp lobes are hit),
/// spread by about `alpha`.
fn near_lobe(rng: &mut Pcg64, wo: [f32; 3], alpha: f32, eta: f32) -> [f32; 3] {
    let wo = Vec3::from_array(wo);
    let base = if rng.gen_bool(0.5) {
        Vec3::new(-wo.x, -wo.y, wo.z)
    } else {
        match specula_brdf::frame::refract(wo, Vec3::Z, eta) {
            Some((wt, _)) => wt,
            None => Vec3::new(-wo.x, -wo.y, wo.z),
        }
    };
    let spread = (alpha.max(1e-4) * rng.gen_range(0.0..3.0_f32)).min(1.0);
    let jitter = Vec3::from_array(uniform_dir(rng)) * spread;
    let w = (base + jitter).as_dvec3();
    if w.length_squared() == 0.0 {
        return uniform_dir(rng);
    }
    w.normalize().as_vec3().to_array()
}

/// Records of one model: random cases and the sweep. Returns the materials (CPU and packed),
/// the records and each record's sweep cell.
pub struct Batch {
    pub bsdfs: Vec<Bsdf>,
    pub packed: Vec<GpuMaterial>,
    pub records: Vec<Record>,
    pub cells: Vec<Option<(usize, usize)>>,
}

const SPECIAL_COS: [f64; 11] = [
    0.0, 1e-7, -1e-7, 1e-4, -1e-4, 1e-2, -1e-2, 0.5, -0.5, 1.0, -1.0,
];

/// A record for material `mi` at (wo, wi) with random sampler inputs (uc, then u).
fn record(rng: &mut Pcg64, wo: [f32; 3], mi: usize, wi: [f32; 3]) -> Record {
    Record {
        wo,
        material: mi as u32,
        wi,
        uc: rng.r#gen(),
        u: [rng.r#gen(), rng.r#gen()],
        pad: [0.0; 2],
    }
}

pub fn build_batch(model: &Model, opts: &Options, model_index: usize) -> Batch {
    let mut rng = Pcg64::seed_from_u64(
        opts.seed ^ (0x9e37_79b9_7f4a_7c15_u64.wrapping_mul(model_index as u64 + 1)),
    );
    let mut descs: Vec<MaterialDesc> = (0..48)
        .map(|_| random_desc(model, &mut rng, None))
        .collect();
    let random_materials = descs.len();
    let mut sweep_mats = Vec::new();
    if opts.sweep {
        for (ai, &a) in SWEEP_ALPHAS.iter().enumerate() {
            // For dielectrics three interfaces per α: η = 1, η = 1.5 (TIR from inside), η < 1.
            let variants = if model.bsdf == BsdfKind::Dielectric {
                3
            } else {
                1
            };
            for v in 0..variants {
                let mut d = random_desc(model, &mut rng, Some(a));
                d.masking = Masking::SmithCorrelated;
                d.fresnel = FresnelMode::Exact;
                d.lambda = LambdaMode::Exact;
                d.sampling = SamplingMode::Visible;
                if model.bsdf == BsdfKind::Dielectric {
                    (d.int_ior, d.ext_ior) = [(1.0, 1.0), (1.5, 1.0), (1.0, 1.5)][v];
                }
                sweep_mats.push((ai, descs.len()));
                descs.push(d);
            }
        }
    }
    let bsdfs: Vec<Bsdf> = descs.par_iter().map(MaterialDesc::build).collect();
    let packed: Vec<GpuMaterial> = bsdfs.iter().map(GpuMaterial::from_bsdf).collect();
    let eta_of = |i: usize| descs[i].int_ior / descs[i].ext_ior;
    let alpha_of = |i: usize| descs[i].alpha[0];

    let mut records = Vec::with_capacity(opts.cases + 20_000);
    let mut cells = Vec::with_capacity(records.capacity());
    for _ in 0..opts.cases {
        let mi = rng.gen_range(0..random_materials);
        let wo = if rng.gen_bool(0.1) {
            special_dir(&mut rng)
        } else {
            uniform_dir(&mut rng)
        };
        let wi = if rng.gen_bool(0.4) {
            near_lobe(&mut rng, wo, alpha_of(mi), eta_of(mi))
        } else {
            uniform_dir(&mut rng)
        };
        records.push(record(&mut rng, wo, mi, wi));
        cells.push(None);
    }
    const PER_CELL: usize = 256;
    for (ci, &c) in SWEEP_COS.iter().enumerate() {
        for &(ai, mi) in &sweep_mats {
            let per_material = PER_CELL
                / if model.bsdf == BsdfKind::Dielectric {
                    3
                } else {
                    1
                };
            for k in 0..per_material {
                let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                let wo = dir_with_cos(&mut rng, sign * f64::from(c));
                let wi = match k % 4 {
                    0 | 1 => near_lobe(&mut rng, wo, alpha_of(mi), eta_of(mi)),
                    2 => special_dir(&mut rng),
                    _ => uniform_dir(&mut rng),
                };
                records.push(record(&mut rng, wo, mi, wi));
                cells.push(Some((ai, ci)));
            }
        }
    }
    Batch {
        bsdfs,
        packed,
        records,
        cells,
    }
}
