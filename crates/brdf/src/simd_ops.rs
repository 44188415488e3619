//! The operations the intrinsic lane types [`Zmm`](crate::zmm::Zmm) (AVX-512) and
//! [`Ymm`](crate::ymm::Ymm) (AVX2) share in form, each one intrinsic: macros, since the two
//! differ only in the intrinsics' names. The unsafe blocks they expand to are sound for the
//! reason each lane module states (its type exists only inside the batch clone whose target
//! features the intrinsics need).

/// `impl Trait for $t` with `fn f(self, o) = $t(intrinsic(self.0, o.0))`, one per
/// (Trait, method, intrinsic) triple.
macro_rules! simd_binops {
    ($t:ident: $(($tr:ident, $f:ident, $intr:ident)),+ $(,)?) => {
        $(
            impl $tr for $t {
                type Output = $t;
                #[inline(always)]
                fn $f(self, o: $t) -> $t {
                    // SAFETY: the target feature is present (module doc of `$t`).
                    $t(unsafe { $intr(self.0, o.0) })
                }
            }
        )+
    };
}

/// Inside `impl Lane for $t`: `splat`, `sqrt`, `min`, `max` and the five compares into `$m`.
/// `vminps(a, b)` / `vmaxps(a, b)` are exactly `if a < b { a } else { b }` / `>` per lane,
/// the NaN rule included; the compares are ordered, `!=` unordered (true for NaN), as f32's.
macro_rules! simd_lane_common {
    ($t:ident, $m:ident, $set1:ident, $sqrt:ident, $min:ident, $max:ident, $cmp:ident) => {
        #[inline(always)]
        fn splat(x: f32) -> Self {
            // SAFETY: the target feature is present (module doc of `$t`).
            $t(unsafe { $set1(x) })
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            // SAFETY: as above.
            $t(unsafe { $sqrt(self.0) })
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            // SAFETY: as above.
            $t(unsafe { $min(self.0, o.0) })
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            // SAFETY: as above.
            $t(unsafe { $max(self.0, o.0) })
        }
        #[inline(always)]
        fn lt(self, o: Self) -> $m {
            // SAFETY: as above.
            $m(unsafe { $cmp::<_CMP_LT_OQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn le(self, o: Self) -> $m {
            // SAFETY: as above.
            $m(unsafe { $cmp::<_CMP_LE_OQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn gt(self, o: Self) -> $m {
            // SAFETY: as above.
            $m(unsafe { $cmp::<_CMP_GT_OQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn ge(self, o: Self) -> $m {
            // SAFETY: as above.
            $m(unsafe { $cmp::<_CMP_GE_OQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn ne(self, o: Self) -> $m {
            // SAFETY: as above.
            $m(unsafe { $cmp::<_CMP_NEQ_UQ>(self.0, o.0) })
        }
    };
}

pub(crate) use {simd_binops, simd_lane_common};
