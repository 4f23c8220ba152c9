//! The arithmetic the contact laws are written in: one `f64`, or [`LANES`] contacts side by side
//! ([`Lanes`]), so that the batched pair pass runs each law's own code on several contacts at a
//! time.
//!
//! Every operation of a lane is the IEEE operation the scalar code does (add, subtract,
//! multiply, divide and square root, all correctly rounded; a comparison; a choice), so a lane
//! gives bit for bit what `f64` gives from the same inputs. Nothing here contracts a·b + c into
//! one fused operation, and Rust never does so by itself.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// Contacts computed side by side by the batched pair pass: four, one AVX2 register of `f64`.
pub const LANES: usize = 4;

/// A real number, or several side by side, with the operations the contact laws use.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The result of a comparison: one `bool` per lane.
    type Mask: Copy;
    /// The same value in every lane.
    fn splat(x: f64) -> Self;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// `self > other`, lane by lane (false where either is NaN).
    fn gt(self, other: Self) -> Self::Mask;
    /// `yes` where the mask holds, `no` elsewhere.
    fn select(mask: Self::Mask, yes: Self, no: Self) -> Self;
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn gt(self, other: f64) -> bool {
        self > other
    }
    #[inline(always)]
    fn select(mask: bool, yes: f64, no: f64) -> f64 {
        if mask {
            yes
        } else {
            no
        }
    }
}

/// [`LANES`] values side by side; every operation is the `f64` one, lane by lane.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Lanes(pub [f64; LANES]);

impl Lanes {
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Lanes {
        Lanes(self.0.map(f))
    }

    #[inline(always)]
    fn zip(self, other: Lanes, f: impl Fn(f64, f64) -> f64) -> Lanes {
        Lanes(std::array::from_fn(|l| f(self.0[l], other.0[l])))
    }
}

macro_rules! lane_op {
    ($trait:ident, $method:ident, $op:tt) => {
        impl $trait for Lanes {
            type Output = Lanes;
            #[inline(always)]
            fn $method(self, other: Lanes) -> Lanes {
                self.zip(other, |a, b| a $op b)
            }
        }
    };
}

lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl Neg for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn neg(self) -> Lanes {
        self.map(|a| -a)
    }
}

impl Real for Lanes {
    type Mask = [bool; LANES];
    #[inline(always)]
    fn splat(x: f64) -> Lanes {
        Lanes([x; LANES])
    }
    #[inline(always)]
    fn sqrt(self) -> Lanes {
        self.map(f64::sqrt)
    }
    #[inline(always)]
    fn abs(self) -> Lanes {
        self.map(f64::abs)
    }
    #[inline(always)]
    fn gt(self, other: Lanes) -> [bool; LANES] {
        std::array::from_fn(|l| self.0[l] > other.0[l])
    }
    #[inline(always)]
    fn select(mask: [bool; LANES], yes: Lanes, no: Lanes) -> Lanes {
        Lanes(std::array::from_fn(|l| {
            if mask[l] {
                yes.0[l]
            } else {
                no.0[l]
            }
        }))
    }
}

/// a − b.
#[inline(always)]
pub fn sub<T: Real>(a: &[T; 3], b: &[T; 3]) -> [T; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// a · b, summed x, y, z in that order.
#[inline(always)]
pub fn dot<T: Real>(a: &[T; 3], b: &[T; 3]) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// a × b.
#[inline(always)]
pub fn cross<T: Real>(a: &[T; 3], b: &[T; 3]) -> [T; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// a += b.
#[inline(always)]
pub fn add_to<T: Real>(a: &mut [T; 3], b: &[T; 3]) {
    for k in 0..3 {
        a[k] = a[k] + b[k];
    }
}

/// A law's parameters of one material pair, and the same parameters of [`LANES`] pairs side by
/// side, for the batched pair pass.
pub trait PerLane: Copy {
    /// The parameters, one lane per pair.
    type Lanes: Copy;
    /// These parameters in every lane (the lanes' pairs are all of one material pair).
    fn splat(&self) -> Self::Lanes;
    /// Lane l holding `each[l]`.
    fn gather(each: [&Self; LANES]) -> Self::Lanes;
}

/// [`PerLane`] for a parameter struct `Name<T = f64>` whose fields are all `T`: each field
/// splat or gathered into [`Lanes`].
macro_rules! per_lane {
    ($name:ident { $($field:ident),+ $(,)? }) => {
        impl $crate::physics::real::PerLane for $name<f64> {
            type Lanes = $name<$crate::physics::real::Lanes>;
            #[inline(always)]
            fn splat(&self) -> Self::Lanes {
                $name {
                    $($field: <$crate::physics::real::Lanes as $crate::physics::real::Real>::splat(
                        self.$field,
                    )),+
                }
            }
            #[inline(always)]
            fn gather(each: [&Self; $crate::physics::real::LANES]) -> Self::Lanes {
                $name { $($field: $crate::physics::real::Lanes(each.map(|p| p.$field))),+ }
            }
        }
    };
}
pub(crate) use per_lane;

#[cfg(test)]
mod tests {
    use super::*;

    /// Each lane gives what `f64` gives, bit for bit, on awkward values too (signed zeros,
    /// infinities, NaN, subnormals).
    #[test]
    fn lanes_are_the_scalar_operations() {
        let xs = [
            0.0,
            -0.0,
            1.0,
            -2.5,
            1e-310,
            3.0e300,
            f64::INFINITY,
            f64::NAN,
            0.1,
            7.0,
        ];
        for &a in &xs {
            for &b in &xs {
                let (la, lb) = (Lanes([a, b, b, a]), Lanes([b, a, a, b]));
                let ops: [(Lanes, [f64; 4]); 5] = [
                    (la + lb, [a + b, b + a, b + a, a + b]),
                    (la - lb, [a - b, b - a, b - a, a - b]),
                    (la * lb, [a * b, b * a, b * a, a * b]),
                    (la / lb, [a / b, b / a, b / a, a / b]),
                    (-la, [-a, -b, -b, -a]),
                ];
                for (got, want) in ops {
                    assert_eq!(got.0.map(f64::to_bits), want.map(f64::to_bits), "{a} {b}");
                }
                let root = Real::sqrt(la).0.map(f64::to_bits);
                assert_eq!(root[0], a.sqrt().to_bits());
                assert_eq!(Real::abs(la).0[1].to_bits(), b.abs().to_bits());
                let m = la.gt(lb);
                assert_eq!(m[0], a > b);
                let s = Lanes::select(m, la, lb).0[0];
                assert_eq!(s.to_bits(), f64::select(a > b, a, b).to_bits());
            }
        }
    }
}
