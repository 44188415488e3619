//! Structure-of-arrays batch evaluation and sampling (CPU only; no WGSL twin — a GPU batch is
//! one invocation per element of the same dispatch).
//!
//! - [`eval_pdf_batch`] computes `Bxdf::eval_pdf` for every pair `(wo[j], wi[j])`. Models with a
//!   lane kernel (Lambert; the rough GGX and Beckmann conductor, dielectric and plastic with
//!   Smith correlated masking, visible-normal sampling, exact Fresnel where the model has a
//!   choice and no energy compensation) run it [`WIDE_LANES`] (AVX-512, on `zmm::Zmm`) or
//!   [`LANES`] (AVX2 on `ymm::Ymm`, baseline on `F32s`) pairs at a time: the kernel is the
//!   same generic function the scalar path calls with one `f32` lane, so there is one
//!   definition of each formula, and since every lane operation is one correctly rounded IEEE
//!   operation with nothing fused, the batch results are bit-identical to the scalar ones (the
//!   tests assert 0 ulp). The loop is compiled several times (`multiversion`): AVX-512
//!   (F+VL), AVX2 + FMA, and baseline x86-64, and the best the CPU supports is chosen at run
//!   time, so one binary runs everywhere. Other models loop over the scalar `eval_pdf`.
//! - [`eval_pdf_batch_par`] splits the batch across rayon's threads (blocks of [`PAR_BLOCK`]).
//! - [`sample_batch`] / [`sample_batch_par`] draw one sample per element with
//!   `Bxdf::sample` (scalar per element: the samplers branch per lane — Beckmann's
//!   Newton iteration, the lobe choice — so they stay scalar here).

use crate::bsdf::{Bsdf, Bxdf};
use crate::conductor::{ConductorLanes, RoughConductor};
use crate::dielectric::{DielectricLanes, RoughDielectric};
use crate::lambert::Lambert;
use crate::lane::{F32s, LANES, V3};
use crate::microfacet::{BeckmannNdf, GgxNdf};
use crate::plastic::{PlasticLanes, RoughPlastic};
#[cfg(target_arch = "x86_64")]
use crate::ymm::Ymm;
#[cfg(target_arch = "x86_64")]
use crate::zmm::Zmm;
use glam::{Vec2, Vec3};
use multiversion::multiversion;

/// Elements per rayon task in the parallel entry points.
pub const PAR_BLOCK: usize = 1 << 14;

/// A batch whose arrays do not all have the same length.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum BatchError {
    #[error("batch array `{name}` has {got} elements, expected {expected}")]
    Length {
        name: &'static str,
        got: usize,
        expected: usize,
    },
}

fn check(name: &'static str, got: usize, expected: usize) -> Result<(), BatchError> {
    if got == expected {
        Ok(())
    } else {
        Err(BatchError::Length {
            name,
            got,
            expected,
        })
    }
}

/// Directions as three coordinate arrays (structure of arrays).
#[derive(Clone, Copy, Debug)]
pub struct Dirs<'a> {
    pub x: &'a [f32],
    pub y: &'a [f32],
    pub z: &'a [f32],
}

impl<'a> Dirs<'a> {
    /// Number of directions (the length of `x`; checked by `Dirs::check`).
    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    fn check(&self, name: [&'static str; 3], n: usize) -> Result<(), BatchError> {
        check(name[0], self.x.len(), n)?;
        check(name[1], self.y.len(), n)?;
        check(name[2], self.z.len(), n)
    }

    #[inline]
    fn get(&self, j: usize) -> Vec3 {
        Vec3::new(self.x[j], self.y[j], self.z[j])
    }

    fn split_at(self, mid: usize) -> (Self, Self) {
        let (x0, x1) = self.x.split_at(mid);
        let (y0, y1) = self.y.split_at(mid);
        let (z0, z1) = self.z.split_at(mid);
        (
            Dirs {
                x: x0,
                y: y0,
                z: z0,
            },
            Dirs {
                x: x1,
                y: y1,
                z: z1,
            },
        )
    }

    /// N directions from `j` (j + N ≤ len).
    #[inline(always)]
    fn lanes<const N: usize>(&self, j: usize) -> V3<F32s<N>> {
        V3::new(load(self.x, j), load(self.y, j), load(self.z, j))
    }

    /// The directions from `j` to the end (fewer than N), padded with +z.
    #[inline(always)]
    fn lanes_tail<const N: usize>(&self, j: usize) -> V3<F32s<N>> {
        let pad = |s: &[f32], v: f32| {
            let mut a = [v; N];
            for (i, x) in a.iter_mut().enumerate() {
                if let Some(y) = s.get(j + i) {
                    *x = *y;
                }
            }
            F32s(a)
        };
        V3::new(pad(self.x, 0.0), pad(self.y, 0.0), pad(self.z, 1.0))
    }
}

/// `s[j..j + N]` as one lane value (one bounds check, one vector load).
#[inline(always)]
fn load<const N: usize>(s: &[f32], j: usize) -> F32s<N> {
    let a: &[f32; N] = s[j..j + N].try_into().expect("N elements");
    F32s(*a)
}

/// Owned directions in structure-of-arrays layout.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DirBuf {
    pub x: Vec<f32>,
    pub y: Vec<f32>,
    pub z: Vec<f32>,
}

impl DirBuf {
    pub fn with_capacity(n: usize) -> Self {
        Self {
            x: Vec::with_capacity(n),
            y: Vec::with_capacity(n),
            z: Vec::with_capacity(n),
        }
    }

    pub fn push(&mut self, v: Vec3) {
        self.x.push(v.x);
        self.y.push(v.y);
        self.z.push(v.z);
    }

    pub fn clear(&mut self) {
        self.x.clear();
        self.y.clear();
        self.z.clear();
    }

    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    pub fn as_dirs(&self) -> Dirs<'_> {
        Dirs {
            x: &self.x,
            y: &self.y,
            z: &self.z,
        }
    }
}

impl FromIterator<Vec3> for DirBuf {
    fn from_iter<I: IntoIterator<Item = Vec3>>(it: I) -> Self {
        let mut b = DirBuf::default();
        for v in it {
            b.push(v);
        }
        b
    }
}

/// Outputs of [`eval_pdf_batch`]: f per channel and the pdf.
#[derive(Debug)]
pub struct EvalPdfOut<'a> {
    pub f: [&'a mut [f32]; 3],
    pub pdf: &'a mut [f32],
}

impl<'a> EvalPdfOut<'a> {
    fn check(&self, n: usize) -> Result<(), BatchError> {
        check("f[0]", self.f[0].len(), n)?;
        check("f[1]", self.f[1].len(), n)?;
        check("f[2]", self.f[2].len(), n)?;
        check("pdf", self.pdf.len(), n)
    }

    fn split_at(self, mid: usize) -> (EvalPdfOut<'a>, EvalPdfOut<'a>) {
        let [r, g, b] = self.f;
        let (r0, r1) = r.split_at_mut(mid);
        let (g0, g1) = g.split_at_mut(mid);
        let (b0, b1) = b.split_at_mut(mid);
        let (p0, p1) = self.pdf.split_at_mut(mid);
        (
            EvalPdfOut {
                f: [r0, g0, b0],
                pdf: p0,
            },
            EvalPdfOut {
                f: [r1, g1, b1],
                pdf: p1,
            },
        )
    }

    /// Stores N results at `j` (j + N ≤ len): fixed-size copies, so vector stores.
    #[inline(always)]
    fn store<const N: usize>(&mut self, j: usize, f: V3<F32s<N>>, pdf: F32s<N>) {
        self.f[0][j..j + N].copy_from_slice(&f.x.0);
        self.f[1][j..j + N].copy_from_slice(&f.y.0);
        self.f[2][j..j + N].copy_from_slice(&f.z.0);
        self.pdf[j..j + N].copy_from_slice(&pdf.0);
    }

    /// Stores the first `len − j` (< N) results at `j`.
    #[inline(always)]
    fn store_tail<const N: usize>(&mut self, j: usize, f: V3<F32s<N>>, pdf: F32s<N>) {
        let m = self.pdf.len() - j;
        self.f[0][j..].copy_from_slice(&f.x.0[..m]);
        self.f[1][j..].copy_from_slice(&f.y.0[..m]);
        self.f[2][j..].copy_from_slice(&f.z.0[..m]);
        self.pdf[j..].copy_from_slice(&pdf.0[..m]);
    }

    #[inline]
    fn set(&mut self, j: usize, f: Vec3, pdf: f32) {
        self.f[0][j] = f.x;
        self.f[1][j] = f.y;
        self.f[2][j] = f.z;
        self.pdf[j] = pdf;
    }
}

/// Owned outputs of [`eval_pdf_batch`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EvalPdfBuf {
    pub f: [Vec<f32>; 3],
    pub pdf: Vec<f32>,
}

impl EvalPdfBuf {
    /// Zeroed outputs for `n` elements.
    pub fn zeros(n: usize) -> Self {
        Self {
            f: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            pdf: vec![0.0; n],
        }
    }

    /// Resizes to `n` elements (new elements are 0).
    pub fn resize(&mut self, n: usize) {
        for c in &mut self.f {
            c.resize(n, 0.0);
        }
        self.pdf.resize(n, 0.0);
    }

    pub fn as_out(&mut self) -> EvalPdfOut<'_> {
        let [r, g, b] = &mut self.f;
        EvalPdfOut {
            f: [r, g, b],
            pdf: &mut self.pdf,
        }
    }

    /// Element `j` as (f, pdf).
    pub fn get(&self, j: usize) -> (Vec3, f32) {
        (
            Vec3::new(self.f[0][j], self.f[1][j], self.f[2][j]),
            self.pdf[j],
        )
    }
}

/// One multiversioned batch function per lane kernel (AVX-512, AVX2 + FMA, baseline): full
/// groups of N lanes first (fixed-size loads and stores), then one padded group for the
/// remainder. N is [`WIDE_LANES`] in the AVX-512 clone, where the kernel runs on
/// `zmm::Zmm` (one 512-bit register per value, AVX-512F intrinsics: the SLP vectorizer did not
/// rebuild 16-wide vectors from `F32s<16>`'s loops in the larger kernels), and [`LANES`] in
/// the others: `ymm::Ymm` in the AVX2 clone (its table look-ups are permutes, 1.4× on the
/// plastic), `F32s` in the baseline one (16 lanes there would only double the register
/// pressure), chosen per clone (`selected_target!`). The kernel expression is
/// written into the loop itself, not passed as a closure: a closure is a function of its own,
/// compiled without the clone's target features (it ran SSE2 code under the AVX-512 clone),
/// while the `#[inline(always)]` kernels inlined here are compiled for the clone's instruction
/// set.
macro_rules! batch_fn {
    ($name:ident, $k:ty, |$kk:ident, $a:ident, $b:ident| $body:expr) => {
        #[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma"))]
        fn $name($kk: &$k, wo: Dirs, wi: Dirs, out: &mut EvalPdfOut) {
            // `$n` lanes per step; `$to` turns the loaded `F32s<$n>` into the kernel's lane
            // type and `$from` back (`Zmm` in the AVX-512 clone, `Ymm` in the AVX2 one, the
            // identity for `F32s` in the baseline one).
            macro_rules! lanes_loop {
                ($n:expr, $to:expr, $from:expr) => {{
                    const N: usize = $n;
                    let n = wo.len();
                    let full = n - n % N;
                    let mut j = 0;
                    while j < full {
                        let ($a, $b) = (wo.lanes::<N>(j).map($to), wi.lanes::<N>(j).map($to));
                        let (f, p) = $body;
                        out.store(j, f.map($from), $from(p));
                        j += N;
                    }
                    if j < n {
                        let ($a, $b) = (
                            wo.lanes_tail::<N>(j).map($to),
                            wi.lanes_tail::<N>(j).map($to),
                        );
                        let (f, p) = $body;
                        out.store_tail(j, f.map($from), $from(p));
                    }
                }};
            }
            #[cfg(target_arch = "x86_64")]
            if multiversion::target::selected_target!().supports_feature_str("avx512f") {
                return lanes_loop!(WIDE_LANES, Zmm::from_lanes, Zmm::to_lanes);
            }
            #[cfg(target_arch = "x86_64")]
            if multiversion::target::selected_target!().supports_feature_str("avx2") {
                return lanes_loop!(LANES, Ymm::from_lanes, Ymm::to_lanes);
            }
            lanes_loop!(LANES, std::convert::identity, std::convert::identity)
        }
    };
}

/// Lanes per value in the AVX-512 clone of the batch kernels (16 × f32 = one zmm register,
/// `zmm::Zmm`). Measured on a 2-core Zen 5 (full-width AVX-512), one thread: 16 lanes against
/// 8 took the GGX conductor 257 → 473–515 Mevals/s and the GGX dielectric 332 → 585–597;
/// `Zmm` instead of `F32s<16>` the Beckmann conductor 193 → 299 (docs/PERFORMANCE.md).
pub const WIDE_LANES: usize = 16;

/// A scalar f as an RGB triple.
#[inline(always)]
fn grey<L: crate::lane::Lane>((f, p): (L, L)) -> (V3<L>, L) {
    (V3::new(f, f, f), p)
}

batch_fn!(conductor_ggx_batch, RoughConductor<GgxNdf>, |k, a, b| k
    .eval_pdf(a, b));
batch_fn!(
    conductor_beckmann_batch,
    RoughConductor<BeckmannNdf>,
    |k, a, b| k.eval_pdf(a, b)
);
batch_fn!(dielectric_ggx_batch, RoughDielectric<GgxNdf>, |k, a, b| {
    grey(k.eval_pdf(a, b))
});
batch_fn!(
    dielectric_beckmann_batch,
    RoughDielectric<BeckmannNdf>,
    |k, a, b| grey(k.eval_pdf(a, b))
);
batch_fn!(lambert_batch, Lambert, |l, a, b| l.eval_pdf_lanes(a, b));
batch_fn!(plastic_ggx_batch, RoughPlastic<GgxNdf>, |k, a, b| k
    .eval_pdf(a, b));
batch_fn!(
    plastic_beckmann_batch,
    RoughPlastic<BeckmannNdf>,
    |k, a, b| k.eval_pdf(a, b)
);

/// Which lane kernel, if any, a BSDF runs in a batch.
enum Kernel<'a> {
    Conductor(&'a ConductorLanes),
    Dielectric(DielectricLanes),
    Lambert(&'a Lambert),
    Plastic(&'a PlasticLanes),
    Scalar,
}

fn kernel_of(bsdf: &Bsdf) -> Kernel<'_> {
    match bsdf {
        Bsdf::Diffuse(l) => Kernel::Lambert(l),
        Bsdf::Conductor(c) if c.ms.is_none() && !c.mf.effectively_smooth() => {
            c.lanes.as_ref().map_or(Kernel::Scalar, Kernel::Conductor)
        }
        Bsdf::Dielectric(d) => DielectricLanes::new(d).map_or(Kernel::Scalar, Kernel::Dielectric),
        Bsdf::Plastic(p) => p.lanes.as_ref().map_or(Kernel::Scalar, Kernel::Plastic),
        _ => Kernel::Scalar,
    }
}

/// Does `bsdf` run a SIMD lane kernel in [`eval_pdf_batch`] (else a scalar loop)?
pub fn has_lane_kernel(bsdf: &Bsdf) -> bool {
    !matches!(kernel_of(bsdf), Kernel::Scalar)
}

/// The instruction set the lane kernels run on this CPU ("avx512", "avx2+fma" or
/// "baseline"), as `multiversion` selects it.
pub fn simd_target() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx512f")
            && std::is_x86_feature_detected!("avx512vl")
            && std::is_x86_feature_detected!("avx2")
            && std::is_x86_feature_detected!("fma")
        {
            return "avx512";
        }
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            return "avx2+fma";
        }
    }
    "baseline"
}

fn eval_pdf_unchecked(bsdf: &Bsdf, wo: Dirs, wi: Dirs, out: &mut EvalPdfOut) {
    match kernel_of(bsdf) {
        Kernel::Conductor(ConductorLanes::Ggx(k)) => conductor_ggx_batch(k, wo, wi, out),
        Kernel::Conductor(ConductorLanes::Beckmann(k)) => conductor_beckmann_batch(k, wo, wi, out),
        Kernel::Dielectric(DielectricLanes::Ggx(k)) => dielectric_ggx_batch(&k, wo, wi, out),
        Kernel::Dielectric(DielectricLanes::Beckmann(k)) => {
            dielectric_beckmann_batch(&k, wo, wi, out)
        }
        Kernel::Lambert(l) => lambert_batch(l, wo, wi, out),
        Kernel::Plastic(PlasticLanes::Ggx(k)) => plastic_ggx_batch(k, wo, wi, out),
        Kernel::Plastic(PlasticLanes::Beckmann(k)) => plastic_beckmann_batch(k, wo, wi, out),
        Kernel::Scalar => {
            for j in 0..wo.len() {
                let (f, p) = bsdf.eval_pdf(wo.get(j), wi.get(j));
                out.set(j, f, p);
            }
        }
    }
}

/// `bsdf.eval_pdf(wo[j], wi[j])` for every j, on the calling thread.
pub fn eval_pdf_batch(
    bsdf: &Bsdf,
    wo: Dirs,
    wi: Dirs,
    mut out: EvalPdfOut,
) -> Result<(), BatchError> {
    let n = wo.len();
    wo.check(["wo.x", "wo.y", "wo.z"], n)?;
    wi.check(["wi.x", "wi.y", "wi.z"], n)?;
    out.check(n)?;
    eval_pdf_unchecked(bsdf, wo, wi, &mut out);
    Ok(())
}

/// [`eval_pdf_batch`] across rayon's threads (the current pool), in blocks of [`PAR_BLOCK`].
pub fn eval_pdf_batch_par(
    bsdf: &Bsdf,
    wo: Dirs,
    wi: Dirs,
    out: EvalPdfOut,
) -> Result<(), BatchError> {
    let n = wo.len();
    wo.check(["wo.x", "wo.y", "wo.z"], n)?;
    wi.check(["wi.x", "wi.y", "wi.z"], n)?;
    out.check(n)?;
    fn go(bsdf: &Bsdf, wo: Dirs, wi: Dirs, mut out: EvalPdfOut) {
        let n = wo.len();
        if n <= PAR_BLOCK {
            eval_pdf_unchecked(bsdf, wo, wi, &mut out);
            return;
        }
        // Split on a multiple of every lane width so that only the last block has a padded
        // tail.
        let mid = (n / 2).div_ceil(WIDE_LANES) * WIDE_LANES;
        let (wo0, wo1) = wo.split_at(mid);
        let (wi0, wi1) = wi.split_at(mid);
        let (o0, o1) = out.split_at(mid);
        rayon::join(|| go(bsdf, wo0, wi0, o0), || go(bsdf, wo1, wi1, o1));
    }
    go(bsdf, wo, wi, out);
    Ok(())
}

/// Inputs of [`sample_batch`]: wo, the lobe choice `uc` and the direction sample (u0, u1).
#[derive(Clone, Copy, Debug)]
pub struct SampleIn<'a> {
    pub wo: Dirs<'a>,
    pub uc: &'a [f32],
    pub u0: &'a [f32],
    pub u1: &'a [f32],
}

impl SampleIn<'_> {
    fn check(&self) -> Result<usize, BatchError> {
        let n = self.wo.len();
        self.wo.check(["wo.x", "wo.y", "wo.z"], n)?;
        check("uc", self.uc.len(), n)?;
        check("u0", self.u0.len(), n)?;
        check("u1", self.u1.len(), n)?;
        Ok(n)
    }
}

/// Owned outputs of [`sample_batch`]: per element wi, f, pdf, weight and the `FLAG_*` bits;
/// an element without a sample has pdf 0, f = weight = 0, wi = 0 and flags 0.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SampleBuf {
    pub wi: DirBuf,
    pub f: [Vec<f32>; 3],
    pub pdf: Vec<f32>,
    pub weight: [Vec<f32>; 3],
    pub flags: Vec<u32>,
}

impl SampleBuf {
    /// The sample of element `j` (`None` where there was none).
    pub fn get(&self, j: usize) -> Option<crate::Sample> {
        (self.pdf[j] > 0.0).then(|| crate::Sample {
            wi: Vec3::new(self.wi.x[j], self.wi.y[j], self.wi.z[j]),
            f: Vec3::new(self.f[0][j], self.f[1][j], self.f[2][j]),
            pdf: self.pdf[j],
            weight: Vec3::new(self.weight[0][j], self.weight[1][j], self.weight[2][j]),
            flags: self.flags[j],
        })
    }

    fn push(&mut self, s: Option<crate::Sample>) {
        let s = s.unwrap_or(crate::Sample {
            wi: Vec3::ZERO,
            f: Vec3::ZERO,
            pdf: 0.0,
            weight: Vec3::ZERO,
            flags: 0,
        });
        self.wi.push(s.wi);
        for c in 0..3 {
            self.f[c].push(s.f[c]);
            self.weight[c].push(s.weight[c]);
        }
        self.pdf.push(s.pdf);
        self.flags.push(s.flags);
    }

    fn append(&mut self, mut o: SampleBuf) {
        self.wi.x.append(&mut o.wi.x);
        self.wi.y.append(&mut o.wi.y);
        self.wi.z.append(&mut o.wi.z);
        for c in 0..3 {
            self.f[c].append(&mut o.f[c]);
            self.weight[c].append(&mut o.weight[c]);
        }
        self.pdf.append(&mut o.pdf);
        self.flags.append(&mut o.flags);
    }
}

fn sample_range(bsdf: &Bsdf, inp: &SampleIn, lo: usize, hi: usize) -> SampleBuf {
    let mut out = SampleBuf::default();
    for j in lo..hi {
        out.push(bsdf.sample(inp.wo.get(j), inp.uc[j], Vec2::new(inp.u0[j], inp.u1[j])));
    }
    out
}

/// `bsdf.sample(wo[j], uc[j], (u0[j], u1[j]))` for every j, on the calling thread.
pub fn sample_batch(bsdf: &Bsdf, inp: SampleIn) -> Result<SampleBuf, BatchError> {
    let n = inp.check()?;
    Ok(sample_range(bsdf, &inp, 0, n))
}

/// [`sample_batch`] across rayon's threads, in blocks of [`PAR_BLOCK`], results in order.
pub fn sample_batch_par(bsdf: &Bsdf, inp: SampleIn) -> Result<SampleBuf, BatchError> {
    use rayon::prelude::*;
    let n = inp.check()?;
    let parts: Vec<SampleBuf> = (0..n.div_ceil(PAR_BLOCK))
        .into_par_iter()
        .map(|b| sample_range(bsdf, &inp, b * PAR_BLOCK, ((b + 1) * PAR_BLOCK).min(n)))
        .collect();
    let mut out = SampleBuf::default();
    for p in parts {
        out.append(p);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn length_mismatch_is_an_error() {
        let b = crate::MaterialDesc::from_json_str(r#"{"bsdf":"diffuse","reflectance":0.5}"#)
            .unwrap()
            .build();
        let d = DirBuf::from_iter([Vec3::Z, Vec3::Z]);
        let short = DirBuf::from_iter([Vec3::Z]);
        let mut out = EvalPdfBuf::zeros(2);
        let e = eval_pdf_batch(&b, d.as_dirs(), short.as_dirs(), out.as_out());
        assert!(matches!(e, Err(BatchError::Length { name: "wi.x", .. })));
    }
}
