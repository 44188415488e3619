//! [`Zmm`]: the [`Lane`] type of the batch path's AVX-512 clone, 16 f32 in one `__m512`
//! register, each operation one AVX-512F intrinsic (x86-64 only; CPU only).
//!
//! Why not [`F32s<16>`](crate::lane::F32s): that type is an array whose operations are loops,
//! and LLVM's SLP vectorizer has to rebuild vectors from the unrolled scalar code. For the
//! larger kernels it did not (measured on the Beckmann conductor, 2026-12-24: of the 789
//! instructions of the hot loop, 150 were scalar `…ss` and 182 128/256-bit — the two Smith Λ
//! chains of wo and wi were regrouped across lanes into 8 + 4 + 1 + … pieces). Here every value
//! *is* a vector in the IR, so there is nothing to rebuild.
//!
//! Every operation is the same correctly rounded IEEE-754 operation as on `f32` (add, sub,
//! mul, div, sqrt; `vminps`/`vmaxps` are exactly `if a < b { a } else { b }` and
//! `if a > b { a } else { b }`, NaN rule included; ordered compares, unordered `!=`), so a
//! kernel gives the same bits on `Zmm` as on `f32` (asserted by `tests/batch.rs`, 0 ulp).
//!
//! Safety: the intrinsics need AVX-512F at run time. The type is crate-private and is only
//! constructed inside the AVX-512 clone of the batch kernels (`batch::batch_fn!`), which
//! `multiversion` calls only after detecting `avx512f` (and `avx512vl`, `avx2`, `fma`). The
//! intrinsics are inlined into that clone (its target features), as the disassembly shows.

#![expect(
    unsafe_code,
    reason = "AVX-512 intrinsics: sound only inside the AVX-512 clone, see the module doc"
)]

use crate::lane::{F32s, Lane, pow2i_sum};
use crate::simd_ops::{simd_binops, simd_lane_common};
use std::arch::x86_64::*;
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// 16 f32 lanes in one AVX-512 register.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Zmm(__m512);

/// 16 comparison flags, one bit each (an AVX-512 mask register).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Mask16(__mmask16);

impl Zmm {
    #[inline(always)]
    pub(crate) fn from_lanes(a: F32s<16>) -> Self {
        // SAFETY: AVX-512F is present (module doc); the pointer reads 16 f32 of `a`.
        Zmm(unsafe { _mm512_loadu_ps(a.0.as_ptr()) })
    }

    #[inline(always)]
    pub(crate) fn to_lanes(self) -> F32s<16> {
        let mut a = [0.0_f32; 16];
        // SAFETY: as above; the pointer writes the 16 f32 of `a`.
        unsafe { _mm512_storeu_ps(a.as_mut_ptr(), self.0) };
        F32s(a)
    }
}

simd_binops!(Zmm:
    (Add, add, _mm512_add_ps),
    (Sub, sub, _mm512_sub_ps),
    (Mul, mul, _mm512_mul_ps),
    (Div, div, _mm512_div_ps),
);

impl Neg for Zmm {
    type Output = Zmm;
    #[inline(always)]
    fn neg(self) -> Zmm {
        // The sign bit flipped, as f32's `-x` (not 0 − x, which differs at ±0). SAFETY: as above.
        Zmm(unsafe {
            _mm512_castsi512_ps(_mm512_xor_si512(
                _mm512_castps_si512(self.0),
                _mm512_set1_epi32(i32::MIN),
            ))
        })
    }
}

impl BitAnd for Mask16 {
    type Output = Mask16;
    #[inline(always)]
    fn bitand(self, o: Mask16) -> Mask16 {
        Mask16(self.0 & o.0)
    }
}

impl BitOr for Mask16 {
    type Output = Mask16;
    #[inline(always)]
    fn bitor(self, o: Mask16) -> Mask16 {
        Mask16(self.0 | o.0)
    }
}

impl Not for Mask16 {
    type Output = Mask16;
    #[inline(always)]
    fn not(self) -> Mask16 {
        Mask16(!self.0)
    }
}

impl Lane for Zmm {
    type Mask = Mask16;
    simd_lane_common!(
        Zmm,
        Mask16,
        _mm512_set1_ps,
        _mm512_sqrt_ps,
        _mm512_min_ps,
        _mm512_max_ps,
        _mm512_cmp_ps_mask
    );
    #[inline(always)]
    fn abs(self) -> Self {
        // SAFETY: AVX-512F is present (module doc); the sign bit cleared, as f32::abs.
        Zmm(unsafe { _mm512_abs_ps(self.0) })
    }
    #[inline(always)]
    fn pow2i(self) -> Self {
        let s = pow2i_sum(self);
        // SAFETY: as above.
        Zmm(unsafe { _mm512_castsi512_ps(_mm512_slli_epi32::<23>(_mm512_castps_si512(s.0))) })
    }
    #[inline(always)]
    fn select(m: Mask16, a: Self, b: Self) -> Self {
        // blend(k, x, y) takes y where k is set. SAFETY: as above.
        Zmm(unsafe { _mm512_mask_blend_ps(m.0, b.0, a.0) })
    }
    #[inline(always)]
    fn lookup_biased<const N: usize>(self, t: &[f32; N]) -> Self {
        const { assert!(N > 0 && N < i32::MAX as usize) };
        // SAFETY: AVX-512F is present (module doc).
        let k = unsafe {
            let k = _mm512_and_si512(_mm512_castps_si512(self.0), _mm512_set1_epi32(0x007f_ffff));
            _mm512_min_epi32(k, _mm512_set1_epi32((N - 1) as i32))
        };
        if N <= 32 {
            // A table of ≤ 32 entries is two registers and the lookup one two-register
            // permute (`vpermt2ps`, 3 cycles), where a gather of 16 loads took ~25 (measured
            // on the plastic's energy curve: 341 → 845 Mevals/s with the four lookups cut).
            let mut p = [0.0_f32; 32];
            p[..N.min(32)].copy_from_slice(&t[..N.min(32)]);
            // SAFETY: AVX-512F is present; the loads read the 32 f32 of `p`; the permute
            // uses the low 5 bits of each index, all < N ≤ 32.
            Zmm(unsafe {
                let lo = _mm512_loadu_ps(p.as_ptr());
                let hi = _mm512_loadu_ps(p.as_ptr().add(16));
                _mm512_permutex2var_ps(lo, k, hi)
            })
        } else {
            // SAFETY: AVX-512F is present; every index is in [0, N − 1], so the gather reads
            // inside `t` (scale 4 = size of f32).
            Zmm(unsafe { _mm512_i32gather_ps::<4>(k, t.as_ptr()) })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lane::check;

    /// Every operation against the f32 one, bit for bit (`lane::check`; skipped without
    /// AVX-512).
    #[test]
    fn every_operation_matches_f32_bit_for_bit() {
        if !(std::is_x86_feature_detected!("avx512f") && std::is_x86_feature_detected!("avx512vl"))
        {
            eprintln!("skipped: no AVX-512 on this CPU");
            return;
        }
        check::every_op(
            check::values::<16>(0),
            check::values::<16>(5),
            |a| Zmm::from_lanes(F32s(a)),
            |z| z.to_lanes().0,
            |m: Mask16| std::array::from_fn(|i| m.0 >> i & 1 == 1),
        );
    }
}
