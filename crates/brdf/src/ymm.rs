//! [`Ymm`]: the [`Lane`] type of the batch path's AVX2 clone, 8 f32 in one `__m256` register,
//! each operation one AVX/AVX2 intrinsic (x86-64 only; CPU only). The AVX2 counterpart of
//! [`Zmm`](crate::zmm::Zmm), for the same reason: `F32s<8>`'s loops leave the vectors to
//! LLVM's SLP vectorizer, which splits the larger kernels.
//!
//! Every operation is the same correctly rounded IEEE-754 operation as on `f32` (`vminps` /
//! `vmaxps` are `if a < b { a } else { b }` / `>`; ordered compares, unordered `!=`), so the
//! results are bit-identical to the scalar path (`tests/batch.rs`).
//!
//! Safety: the intrinsics need AVX2 at run time. The type is crate-private and is only
//! constructed inside the AVX2 clone of the batch kernels (`batch::batch_fn!`), which
//! `multiversion` calls only after detecting `avx2` and `fma`.

#![expect(
    unsafe_code,
    reason = "AVX2 intrinsics: sound only inside the AVX2 clone, see the module doc"
)]

use crate::lane::{F32s, Lane, pow2i_sum};
use crate::simd_ops::{simd_binops, simd_lane_common};
use std::arch::x86_64::*;
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// 8 f32 lanes in one AVX register.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ymm(__m256);

/// 8 comparison flags, each lane all ones (true) or all zeros.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Mask8(__m256);

impl Ymm {
    #[inline(always)]
    pub(crate) fn from_lanes(a: F32s<8>) -> Self {
        // SAFETY: AVX2 is present (module doc); the pointer reads the 8 f32 of `a`.
        Ymm(unsafe { _mm256_loadu_ps(a.0.as_ptr()) })
    }

    #[inline(always)]
    pub(crate) fn to_lanes(self) -> F32s<8> {
        let mut a = [0.0_f32; 8];
        // SAFETY: as above; the pointer writes the 8 f32 of `a`.
        unsafe { _mm256_storeu_ps(a.as_mut_ptr(), self.0) };
        F32s(a)
    }
}

simd_binops!(Ymm:
    (Add, add, _mm256_add_ps),
    (Sub, sub, _mm256_sub_ps),
    (Mul, mul, _mm256_mul_ps),
    (Div, div, _mm256_div_ps),
);
simd_binops!(Mask8: (BitAnd, bitand, _mm256_and_ps), (BitOr, bitor, _mm256_or_ps));

/// All 32 bits of every lane set.
#[inline(always)]
fn ones() -> __m256 {
    // SAFETY: AVX2 is present (module doc).
    unsafe { _mm256_castsi256_ps(_mm256_set1_epi32(-1)) }
}

impl Neg for Ymm {
    type Output = Ymm;
    #[inline(always)]
    fn neg(self) -> Ymm {
        // The sign bit flipped, as f32's `-x`. SAFETY: as above.
        Ymm(unsafe { _mm256_xor_ps(self.0, _mm256_set1_ps(-0.0)) })
    }
}

impl Not for Mask8 {
    type Output = Mask8;
    #[inline(always)]
    fn not(self) -> Mask8 {
        // SAFETY: as above.
        Mask8(unsafe { _mm256_xor_ps(self.0, ones()) })
    }
}

/// A table of `N` ≤ 32 entries as four registers (zero-padded).
#[inline(always)]
fn table32<const N: usize>(t: &[f32; N]) -> [__m256; 4] {
    let mut p = [0.0_f32; 32];
    p[..N.min(32)].copy_from_slice(&t[..N.min(32)]);
    // SAFETY: AVX2 is present (module doc); each load reads 8 f32 inside `p`. (No
    // `array::from_fn`: its closure would be compiled without the clone's features.)
    unsafe {
        [
            _mm256_loadu_ps(p.as_ptr()),
            _mm256_loadu_ps(p.as_ptr().add(8)),
            _mm256_loadu_ps(p.as_ptr().add(16)),
            _mm256_loadu_ps(p.as_ptr().add(24)),
        ]
    }
}

impl Lane for Ymm {
    type Mask = Mask8;
    simd_lane_common!(
        Ymm,
        Mask8,
        _mm256_set1_ps,
        _mm256_sqrt_ps,
        _mm256_min_ps,
        _mm256_max_ps,
        _mm256_cmp_ps
    );
    #[inline(always)]
    fn abs(self) -> Self {
        // SAFETY: AVX2 is present (module doc); the sign bit cleared, as f32::abs.
        Ymm(unsafe { _mm256_andnot_ps(_mm256_set1_ps(-0.0), self.0) })
    }
    #[inline(always)]
    fn pow2i(self) -> Self {
        let s = pow2i_sum(self);
        // SAFETY: as above.
        Ymm(unsafe { _mm256_castsi256_ps(_mm256_slli_epi32::<23>(_mm256_castps_si256(s.0))) })
    }
    #[inline(always)]
    fn select(m: Mask8, a: Self, b: Self) -> Self {
        // blendv(x, y, m) takes y where m's sign bit is set (masks are all ones or zeros).
        // SAFETY: as above.
        Ymm(unsafe { _mm256_blendv_ps(b.0, a.0, m.0) })
    }
    #[inline(always)]
    fn lookup_biased<const N: usize>(self, t: &[f32; N]) -> Self {
        const { assert!(N > 0 && N < i32::MAX as usize) };
        // SAFETY: AVX2 is present (module doc).
        let k = unsafe {
            let k = _mm256_and_si256(_mm256_castps_si256(self.0), _mm256_set1_epi32(0x007f_ffff));
            _mm256_min_epi32(k, _mm256_set1_epi32((N - 1) as i32))
        };
        if N <= 32 {
            // Four in-register permutes (each by the low 3 bits of the index), then two
            // levels of blends on index bits 3 and 4 (shifted into the sign bit): 9
            // instructions, where a gather issues 8 loads.
            let t = table32(t);
            // SAFETY: AVX2 is present; the permutes use the low 3 bits of each index.
            Ymm(unsafe {
                let r = [
                    _mm256_permutevar8x32_ps(t[0], k),
                    _mm256_permutevar8x32_ps(t[1], k),
                    _mm256_permutevar8x32_ps(t[2], k),
                    _mm256_permutevar8x32_ps(t[3], k),
                ];
                let b3 = _mm256_castsi256_ps(_mm256_slli_epi32::<28>(k));
                let b4 = _mm256_castsi256_ps(_mm256_slli_epi32::<27>(k));
                let lo = _mm256_blendv_ps(r[0], r[1], b3);
                let hi = _mm256_blendv_ps(r[2], r[3], b3);
                _mm256_blendv_ps(lo, hi, b4)
            })
        } else {
            // SAFETY: AVX2 is present; every index is in [0, N − 1], so the gather reads
            // inside `t` (scale 4 = size of f32).
            Ymm(unsafe { _mm256_i32gather_ps::<4>(t.as_ptr(), k) })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lane::check;

    /// Every operation against the f32 one, bit for bit (`lane::check`; skipped without AVX2).
    #[test]
    fn every_operation_matches_f32_bit_for_bit() {
        if !(std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")) {
            eprintln!("skipped: no AVX2 on this CPU");
            return;
        }
        for start in [0, 8] {
            check::every_op(
                check::values::<8>(start),
                check::values::<8>(start + 5),
                |a| Ymm::from_lanes(F32s(a)),
                |y| y.to_lanes().0,
                |m: Mask8| Ymm(m.0).to_lanes().0.map(|f| f.to_bits() == u32::MAX),
            );
        }
    }
}
