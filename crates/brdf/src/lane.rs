//! The lane abstraction that lets one definition of a formula run on one value (`f32`) or on
//! N values at once ([`F32s<N>`], [`LANES`] by default; the batch path's AVX-512 and AVX2
//! clones use `zmm::Zmm` and `ymm::Ymm`, one register of intrinsics, with the same bit-for-bit
//! semantics). CPU only (no WGSL
//! twin: the GPU is SIMT already).
//!
//! [`F32s`] is a plain `[f32; N]` with element-wise operators, written so that LLVM turns
//! each operation into one vector instruction once the caller is inlined into a kernel compiled
//! for a wide target (see `batch`): compares produce all-ones/all-zeros `u32` masks and `select`
//! is a bit blend, so there is no per-lane branch. Every operation is a single IEEE-754
//! correctly rounded operation (+, −, ×, ÷, √, compare, select) and nothing is fused or
//! reordered (Rust never contracts a·b + c into an FMA), so a formula written once over
//! [`Lane`] gives bit-identical results on `f32` and on every lane of [`F32s`], whatever
//! instruction set the kernel was compiled for.

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// Lanes per SIMD value by default: 8 × f32 fills an AVX2 register (the batch path's AVX-512
/// clone uses 16, `batch::WIDE_LANES`).
pub const LANES: usize = 8;

/// A value that is one or several f32 lanes.
pub trait Lane:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The result of a comparison, one flag per lane.
    type Mask: Copy
        + BitAnd<Output = Self::Mask>
        + BitOr<Output = Self::Mask>
        + Not<Output = Self::Mask>;
    fn splat(x: f32) -> Self;
    fn sqrt(self) -> Self;
    fn abs(self) -> Self;
    /// `if self < o { self } else { o }` per lane (the same NaN rule on every type).
    fn min(self, o: Self) -> Self;
    /// `if self > o { self } else { o }` per lane.
    fn max(self, o: Self) -> Self;
    fn lt(self, o: Self) -> Self::Mask;
    fn le(self, o: Self) -> Self::Mask;
    fn gt(self, o: Self) -> Self::Mask;
    fn ge(self, o: Self) -> Self::Mask;
    /// `self != o` per lane (true for NaN, as IEEE-754 `!=`).
    fn ne(self, o: Self) -> Self::Mask;
    /// 2ⁿ per lane for an integer-valued `self` = n in [−126, 127] (built from the exponent
    /// bits: exact, no rounding); n is clamped to that range first.
    fn pow2i(self) -> Self;
    /// Per lane: `a` where `m` is set, else `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// Per lane `t[min(b, N − 1)]`, b the low 23 bits of `self`: for `self` = i + 2²³ with an
    /// integer i ∈ [0, N − 1] (the exact sum `lookup_sum` forms, or one the caller forms
    /// when its index is in range by construction), `t[i]`. [`Self::lookup`] without the clamp
    /// (three operations shorter on the dependency chain); any other input still reads inside
    /// `t`.
    fn lookup_biased<const N: usize>(self, t: &[f32; N]) -> Self;

    /// Per lane `t[i]` for an integer-valued `self` = i (clamped to [0, N − 1] first, NaN to 0;
    /// the index is read from the exponent-free bits of i + 2²³, so no float → int conversion).
    #[inline(always)]
    fn lookup<const N: usize>(self, t: &[f32; N]) -> Self {
        lookup_sum::<Self, N>(self).lookup_biased(t)
    }

    /// Clamped to [lo, hi] (`max` first, so NaN maps to `lo`).
    #[inline(always)]
    fn clamp(self, lo: f32, hi: f32) -> Self {
        self.max(Self::splat(lo)).min(Self::splat(hi))
    }
}

impl Lane for f32 {
    type Mask = bool;
    #[inline(always)]
    fn splat(x: f32) -> Self {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f32::abs(self)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        if self < o { self } else { o }
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        if self > o { self } else { o }
    }
    #[inline(always)]
    fn lt(self, o: Self) -> bool {
        self < o
    }
    #[inline(always)]
    fn le(self, o: Self) -> bool {
        self <= o
    }
    #[inline(always)]
    fn gt(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn ge(self, o: Self) -> bool {
        self >= o
    }
    #[inline(always)]
    fn ne(self, o: Self) -> bool {
        self != o
    }
    #[inline(always)]
    fn pow2i(self) -> Self {
        pow2i_one(self)
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m { a } else { b }
    }
    #[inline(always)]
    fn lookup_biased<const N: usize>(self, t: &[f32; N]) -> Self {
        lookup_biased_one(self, t)
    }
}

/// 2²³: for 0 ≤ x < 2²³, x + 2²³ lies in [2²³, 2²⁴) where the f32 spacing is 1.
pub const TWO23: f32 = 8_388_608.0;

/// `t[min(b, N − 1)]`, b the low 23 bits of `s` ([`Lane::lookup_biased`]).
#[inline(always)]
fn lookup_biased_one<const N: usize>(s: f32, t: &[f32; N]) -> f32 {
    let k = (s.to_bits() & 0x007f_ffff) as usize;
    t[k.min(N - 1)]
}

/// c + 2²³ for c = `i` clamped to [0, N − 1] (NaN → 0): an exact sum whose low 23 bits are the
/// index c (the f32 spacing in [2²³, 2²⁴) is 1). [`Lane::lookup`] is it followed by [`Lane::lookup_biased`].
#[inline(always)]
pub(crate) fn lookup_sum<L: Lane, const N: usize>(i: L) -> L {
    i.max(L::splat(0.0)).min(L::splat((N - 1) as f32)) + L::splat(TWO23)
}

/// ⌊x⌋ for 0 ≤ x < 2²³, exact: x + 2²³ − 2²³ rounds x to the nearest integer r (the spacing
/// there is 1), and ⌊x⌋ = r − 1 where r > x. Only +, −, compare and select, so it runs on
/// lanes; negative or NaN x gives a value ≤ 0 or NaN (callers clamp).
#[inline(always)]
pub fn floor_nonneg<L: Lane>(x: L) -> L {
    let r = (x + L::splat(TWO23)) - L::splat(TWO23);
    L::select(r.gt(x), r - L::splat(1.0), r)
}

/// 2ⁿ from the exponent bits (n integer-valued, clamped to [−126, 127]; NaN maps to −126):
/// k = n + 127 ∈ [1, 254] sits in the low mantissa bits of the exact sum 1.5·2²³ + k, and
/// shifting those bits left by 23 drops the sum's own exponent and leading bit, leaving k as
/// the biased exponent of 2ⁿ. Only float adds, compares and an integer shift: no float → int
/// conversion, which does not vectorize with Rust's saturating `as`.
#[inline(always)]
fn pow2i_one(n: f32) -> f32 {
    f32::from_bits(pow2i_sum(n).to_bits() << 23)
}

/// 1.5·2²³ + c + 127 for c = `n` clamped to [−126, 127] (NaN → −126): the exact sum whose bits,
/// shifted left by 23, are 2ᶜ ([`pow2i_one`]). Shared by every lane type's `pow2i`.
#[inline(always)]
pub(crate) fn pow2i_sum<L: Lane>(n: L) -> L {
    n.max(L::splat(-126.0)).min(L::splat(127.0)) + L::splat(12_583_039.0)
}

/// `N` f32 values (structure of arrays); `N` = [`LANES`] unless a kernel picks its own width
/// (`batch`: 16 under AVX-512, 8 otherwise).
///
/// Every operation is a plain `for` loop over the array, not `std::array::from_fn` or
/// `map`: at 16 lanes those were compiled as out-of-line calls (`core::array::try_from_fn`),
/// outside the target features of the caller's clone, and the kernels ran several times
/// slower; a loop is inlined and vectorized in place.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(transparent)]
pub struct F32s<const N: usize = LANES>(pub [f32; N]);

/// `N` comparison flags, each all ones (true) or all zeros.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(transparent)]
pub struct Mask32<const N: usize = LANES>(pub [u32; N]);

/// `[f(0), …, f(N − 1)]` by a loop (see [`F32s`]).
#[inline(always)]
fn each<T: Copy + Default, const N: usize>(mut f: impl FnMut(usize) -> T) -> [T; N] {
    let mut r = [T::default(); N];
    for (i, x) in r.iter_mut().enumerate() {
        *x = f(i);
    }
    r
}

macro_rules! lanewise {
    ($t:ident, $tr:ident, $f:ident, $op:tt) => {
        impl<const N: usize> $tr for $t<N> {
            type Output = $t<N>;
            #[inline(always)]
            fn $f(self, o: $t<N>) -> $t<N> {
                $t(each(|i| self.0[i] $op o.0[i]))
            }
        }
    };
}
lanewise!(F32s, Add, add, +);
lanewise!(F32s, Sub, sub, -);
lanewise!(F32s, Mul, mul, *);
lanewise!(F32s, Div, div, /);
lanewise!(Mask32, BitAnd, bitand, &);
lanewise!(Mask32, BitOr, bitor, |);

impl<const N: usize> Neg for F32s<N> {
    type Output = F32s<N>;
    #[inline(always)]
    fn neg(self) -> F32s<N> {
        F32s(each(|i| -self.0[i]))
    }
}

impl<const N: usize> Not for Mask32<N> {
    type Output = Mask32<N>;
    #[inline(always)]
    fn not(self) -> Mask32<N> {
        Mask32(each(|i| !self.0[i]))
    }
}

#[inline(always)]
fn flag(b: bool) -> u32 {
    if b { u32::MAX } else { 0 }
}

impl<const N: usize> Lane for F32s<N> {
    type Mask = Mask32<N>;
    #[inline(always)]
    fn splat(x: f32) -> Self {
        F32s([x; N])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F32s(each(|i| self.0[i].sqrt()))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        F32s(each(|i| f32::from_bits(self.0[i].to_bits() & 0x7fff_ffff)))
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        F32s(each(|i| {
            if self.0[i] < o.0[i] {
                self.0[i]
            } else {
                o.0[i]
            }
        }))
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        F32s(each(|i| {
            if self.0[i] > o.0[i] {
                self.0[i]
            } else {
                o.0[i]
            }
        }))
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Mask32<N> {
        Mask32(each(|i| flag(self.0[i] < o.0[i])))
    }
    #[inline(always)]
    fn le(self, o: Self) -> Mask32<N> {
        Mask32(each(|i| flag(self.0[i] <= o.0[i])))
    }
    #[inline(always)]
    fn gt(self, o: Self) -> Mask32<N> {
        Mask32(each(|i| flag(self.0[i] > o.0[i])))
    }
    #[inline(always)]
    fn ge(self, o: Self) -> Mask32<N> {
        Mask32(each(|i| flag(self.0[i] >= o.0[i])))
    }
    #[inline(always)]
    fn ne(self, o: Self) -> Mask32<N> {
        Mask32(each(|i| flag(self.0[i] != o.0[i])))
    }
    #[inline(always)]
    fn pow2i(self) -> Self {
        F32s(each(|i| pow2i_one(self.0[i])))
    }
    #[inline(always)]
    fn lookup_biased<const M: usize>(self, t: &[f32; M]) -> Self {
        F32s(each(|i| lookup_biased_one(self.0[i], t)))
    }
    #[inline(always)]
    fn select(m: Mask32<N>, a: Self, b: Self) -> Self {
        F32s(each(|i| {
            f32::from_bits((m.0[i] & a.0[i].to_bits()) | (!m.0[i] & b.0[i].to_bits()))
        }))
    }
}

/// A 3-vector of lanes (x, y, z each a [`Lane`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3<L> {
    pub x: L,
    pub y: L,
    pub z: L,
}

impl<L: Lane> V3<L> {
    #[inline(always)]
    pub fn new(x: L, y: L, z: L) -> Self {
        Self { x, y, z }
    }
    #[inline(always)]
    pub fn splat(v: [f32; 3]) -> Self {
        Self::new(L::splat(v[0]), L::splat(v[1]), L::splat(v[2]))
    }
    #[inline(always)]
    pub fn dot(self, o: Self) -> L {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// `f` applied to each coordinate.
    #[inline(always)]
    pub fn map<M>(self, f: impl Fn(L) -> M) -> V3<M> {
        V3 {
            x: f(self.x),
            y: f(self.y),
            z: f(self.z),
        }
    }
    #[inline(always)]
    pub fn select(m: L::Mask, a: Self, b: Self) -> Self {
        Self::new(
            L::select(m, a.x, b.x),
            L::select(m, a.y, b.y),
            L::select(m, a.z, b.z),
        )
    }
}

impl V3<f32> {
    #[inline(always)]
    pub fn from_vec3(v: glam::Vec3) -> Self {
        Self::new(v.x, v.y, v.z)
    }
    #[inline(always)]
    pub fn to_vec3(self) -> glam::Vec3 {
        glam::Vec3::new(self.x, self.y, self.z)
    }
}

/// A test of every [`Lane`] operation of a lane type against `f32`'s, bit for bit, shared by
/// the lane types' unit tests.
#[cfg(test)]
pub(crate) mod check {
    use super::Lane;

    /// ±0, NaN, ±∞, a subnormal, and the clamping edges of `pow2i` and `lookup`.
    pub(crate) const VALUES: [f32; 16] = [
        0.0,
        -0.0,
        1.0,
        -2.5,
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        1e-40,
        3.999_999_8,
        -130.0,
        130.0,
        7.0,
        0.5,
        126.6,
        -1.0e30,
        25.0,
    ];

    /// [`VALUES`] from `start` (cyclically), `K` of them.
    pub(crate) fn values<const K: usize>(start: usize) -> [f32; K] {
        std::array::from_fn(|i| VALUES[(start + i) % VALUES.len()])
    }

    /// Every operation on the lanes `x`, `y` (loaded by `load`, read back by `store`, masks
    /// read by `flags`) equals the `f32` operation on each lane, bit for bit; `lookup` on a
    /// 30-entry table (the permute path of the SIMD types) and a 40-entry one (the gather).
    pub(crate) fn every_op<L: Lane, const K: usize>(
        x: [f32; K],
        y: [f32; K],
        load: impl Fn([f32; K]) -> L,
        store: impl Fn(L) -> [f32; K],
        flags: impl Fn(L::Mask) -> [bool; K],
    ) {
        let (a, b) = (load(x), load(y));
        let t30: [f32; 30] = std::array::from_fn(|i| i as f32 * 0.25 + 1.0);
        let t40: [f32; 40] = std::array::from_fn(|i| i as f32 * 0.5 - 3.0);
        let bits = |v: L| store(v).map(f32::to_bits);
        for i in 0..K {
            let (xi, yi) = (x[i], y[i]);
            let same = |got: L, want: f32, op: &str| {
                assert_eq!(bits(got)[i], want.to_bits(), "{op}({xi}, {yi})");
            };
            same(a + b, xi + yi, "add");
            same(a - b, xi - yi, "sub");
            same(a * b, xi * yi, "mul");
            same(a / b, xi / yi, "div");
            same(-a, -xi, "neg");
            same(a.sqrt(), xi.sqrt(), "sqrt");
            same(a.abs(), Lane::abs(xi), "abs");
            same(a.min(b), Lane::min(xi, yi), "min");
            same(a.max(b), Lane::max(xi, yi), "max");
            same(a.pow2i(), Lane::pow2i(xi), "pow2i");
            same(a.lookup(&t30), Lane::lookup(xi, &t30), "lookup");
            same(a.lookup(&t40), Lane::lookup(xi, &t40), "lookup (40)");
            same(
                a.lookup_biased(&t30),
                Lane::lookup_biased(xi, &t30),
                "lookup_biased",
            );
            same(
                a.lookup_biased(&t40),
                Lane::lookup_biased(xi, &t40),
                "lookup_biased (40)",
            );
            same(
                L::select(a.lt(b), a, b),
                f32::select(xi < yi, xi, yi),
                "select",
            );
            assert_eq!(flags(a.lt(b))[i], xi < yi);
            assert_eq!(flags(a.le(b))[i], xi <= yi);
            assert_eq!(flags(a.gt(b))[i], xi > yi);
            assert_eq!(flags(a.ge(b))[i], xi >= yi);
            assert_eq!(flags(a.ne(b))[i], xi != yi);
            let (lt, ne, ge) = (xi < yi, xi != yi, xi >= yi);
            assert_eq!(flags(!(a.lt(b)) & a.ne(b) | a.ge(b))[i], !lt && ne || ge);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_operation_of_f32s_matches_f32() {
        for start in [0, 8] {
            check::every_op(
                check::values::<8>(start),
                check::values::<8>(start + 5),
                F32s,
                |v| v.0,
                |m: Mask32<8>| m.0.map(|b| b == u32::MAX),
            );
        }
    }

    #[test]
    fn select_and_compare_agree_with_scalar() {
        let a: F32s = F32s(std::array::from_fn(|i| i as f32 - 3.5));
        let b = <F32s>::splat(0.25);
        let s = <F32s>::select(a.lt(b), a, b);
        for i in 0..LANES {
            let want = f32::select(a.0[i].lt(b.0[i]), a.0[i], b.0[i]);
            assert_eq!(s.0[i], want);
            assert_eq!(a.min(b).0[i], a.0[i].min(b.0[i]));
            assert_eq!(a.abs().0[i], a.0[i].abs());
        }
    }

    #[test]
    fn floor_and_lookup() {
        // Exact by construction (see `floor_nonneg`): compare with f32::floor on integers, the
        // values just below them, halves (ties of the shifter's rounding) and a large value.
        for x in [
            0.0_f32,
            0.49,
            0.5,
            1.0,
            1.5,
            2.5,
            30.999_998,
            31.0,
            8_388_607.5,
        ] {
            assert_eq!(floor_nonneg(x), x.floor(), "x {x}");
            assert_eq!(floor_nonneg(<F32s>::splat(x)).0[5], x.floor(), "x {x}");
        }
        let t: [f32; 4] = [10.0, 11.0, 12.0, 13.0];
        let i: F32s = F32s([-1.0, 0.0, 1.0, 2.0, 3.0, 4.0, f32::NAN, 2.0]);
        let want = [10.0, 10.0, 11.0, 12.0, 13.0, 13.0, 10.0, 12.0];
        assert_eq!(i.lookup(&t).0, want);
        for (k, w) in want.iter().enumerate() {
            assert_eq!(i.0[k].lookup(&t), *w);
        }
    }
}
