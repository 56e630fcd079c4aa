//! The number types the contact law is written over (`law`): `f64` for one
//! contact, [`F4`] for four at once (in a form the compiler turns into SIMD: four
//! lanes with AVX, two and two with SSE2).
//!
//! Every operation of [`F4`] is the `f64` operation lane by lane (IEEE-754, correctly
//! rounded, no fused multiply-add), so a lane computes exactly the bits of the scalar
//! law, whichever instruction set the compiler picks.

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// Number of contacts per batch.
pub(crate) const LANES: usize = 4;

/// A number type of the contact law: `f64` or [`F4`]; arithmetic by the operators,
/// the rest here.
pub(crate) trait Lane:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    /// One flag per lane: `bool` or [`M4`].
    type Mask: Mask;
    /// Every lane `v`.
    fn splat(v: f64) -> Self;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// The magnitude of `self` with the sign of `sign` (`f64::copysign`).
    fn copysign(self, sign: Self) -> Self;
    /// `f64::min`.
    fn min(self, o: Self) -> Self;
    /// `self > o`.
    fn greater(self, o: Self) -> Self::Mask;
    /// `self >= o`.
    fn greater_eq(self, o: Self) -> Self::Mask;
    /// `self <= o`.
    fn less_eq(self, o: Self) -> Self::Mask;
    /// `self == o`.
    fn equal(self, o: Self) -> Self::Mask;
    /// Per lane: `a` where `m` is set, else `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
}

/// The flags of a [`Lane`]: `&`, `|`, `!` lane by lane.
pub(crate) trait Mask: Copy + BitAnd<Output = Self> + BitOr<Output = Self> + Not<Output = Self> {
    /// Every lane `v`.
    fn splat(v: bool) -> Self;
    /// Whether any lane is set.
    fn any(self) -> bool;
}

impl Mask for bool {
    #[inline(always)]
    fn splat(v: bool) -> Self {
        v
    }
    #[inline(always)]
    fn any(self) -> bool {
        self
    }
}

impl Lane for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        f64::copysign(self, sign)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        f64::min(self, o)
    }
    #[inline(always)]
    fn greater(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn greater_eq(self, o: Self) -> bool {
        self >= o
    }
    #[inline(always)]
    fn less_eq(self, o: Self) -> bool {
        self <= o
    }
    #[inline(always)]
    fn equal(self, o: Self) -> bool {
        self == o
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m {
            a
        } else {
            b
        }
    }
}

/// One `f64` per lane.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct F4(pub(crate) [f64; LANES]);

impl F4 {
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let a = self.0;
        Self(std::array::from_fn(|l| f(a[l])))
    }
    #[inline(always)]
    fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let (a, b) = (self.0, o.0);
        Self(std::array::from_fn(|l| f(a[l], b[l])))
    }
    #[inline(always)]
    fn cmp(self, o: Self, f: impl Fn(f64, f64) -> bool) -> M4 {
        let (a, b) = (self.0, o.0);
        M4(std::array::from_fn(|l| f(a[l], b[l])))
    }
}

macro_rules! lane_op {
    ($tr:ident, $m:ident, $op:tt) => {
        impl $tr for F4 {
            type Output = F4;
            #[inline(always)]
            fn $m(self, o: F4) -> F4 {
                self.zip(o, |a, b| a $op b)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl Neg for F4 {
    type Output = F4;
    #[inline(always)]
    fn neg(self) -> F4 {
        self.map(|a| -a)
    }
}

impl Lane for F4 {
    type Mask = M4;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Self([v; LANES])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(f64::abs)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        self.zip(sign, f64::copysign)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        self.zip(o, f64::min)
    }
    #[inline(always)]
    fn greater(self, o: Self) -> M4 {
        self.cmp(o, |a, b| a > b)
    }
    #[inline(always)]
    fn greater_eq(self, o: Self) -> M4 {
        self.cmp(o, |a, b| a >= b)
    }
    #[inline(always)]
    fn less_eq(self, o: Self) -> M4 {
        self.cmp(o, |a, b| a <= b)
    }
    #[inline(always)]
    fn equal(self, o: Self) -> M4 {
        self.cmp(o, |a, b| a == b)
    }
    #[inline(always)]
    fn select(m: M4, a: Self, b: Self) -> Self {
        let (m, a, b) = (m.0, a.0, b.0);
        F4(std::array::from_fn(|l| if m[l] { a[l] } else { b[l] }))
    }
}

/// One flag per lane.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct M4(pub(crate) [bool; LANES]);

impl BitAnd for M4 {
    type Output = M4;
    #[inline(always)]
    fn bitand(self, o: M4) -> M4 {
        let (a, b) = (self.0, o.0);
        M4(std::array::from_fn(|l| a[l] & b[l]))
    }
}

impl BitOr for M4 {
    type Output = M4;
    #[inline(always)]
    fn bitor(self, o: M4) -> M4 {
        let (a, b) = (self.0, o.0);
        M4(std::array::from_fn(|l| a[l] | b[l]))
    }
}

impl Not for M4 {
    type Output = M4;
    #[inline(always)]
    fn not(self) -> M4 {
        let a = self.0;
        M4(std::array::from_fn(|l| !a[l]))
    }
}

impl Mask for M4 {
    #[inline(always)]
    fn splat(v: bool) -> Self {
        M4([v; LANES])
    }
    #[inline(always)]
    fn any(self) -> bool {
        self.0.iter().any(|&a| a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each operation of `F4` is the `f64` operation in every lane, to the bit
    /// (signed zeros, infinities and NaN included).
    #[test]
    fn lanes_are_the_scalar_operations() {
        let v = [0.0, -0.0, 1.5, -2.25, 1e-300, f64::INFINITY, f64::NAN, 3.0f64.sqrt()];
        let bits = |x: f64| x.to_bits();
        for (k, &a) in v.iter().enumerate() {
            let b4: [f64; LANES] = std::array::from_fn(|l| v[(k + l + 1) % v.len()]);
            let (a4, b4) = (F4::splat(a), F4(b4));
            let m = a4.greater(b4);
            for l in 0..LANES {
                let b = b4.0[l];
                for (got, want) in [
                    ((a4 + b4).0[l], a + b),
                    ((a4 - b4).0[l], a - b),
                    ((a4 * b4).0[l], a * b),
                    ((a4 / b4).0[l], a / b),
                    ((-b4).0[l], -b),
                    (b4.sqrt().0[l], b.sqrt()),
                    (b4.abs().0[l], b.abs()),
                    (a4.copysign(b4).0[l], a.copysign(b)),
                    (a4.min(b4).0[l], a.min(b)),
                    (F4::select(m, a4, b4).0[l], f64::select(a > b, a, b)),
                ] {
                    assert_eq!(bits(got), bits(want), "{a} {b}");
                }
                assert_eq!(m.0[l], a > b);
                assert_eq!(a4.greater_eq(b4).0[l], a >= b);
                assert_eq!(a4.less_eq(b4).0[l], a <= b);
                assert_eq!(a4.equal(b4).0[l], a == b);
                assert_eq!((m & !a4.equal(b4)).0[l], (a > b) & (a != b));
                assert_eq!((m | a4.equal(b4)).0[l], (a > b) | (a == b));
            }
            assert_eq!(m.any(), (0..LANES).any(|l| a > b4.0[l]));
        }
    }
}
