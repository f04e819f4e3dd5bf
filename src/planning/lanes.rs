//! Numbers, 3-vectors and truth values in `N` lanes: the same IEEE
//! operation on every lane, written as loops the compiler turns into vector
//! instructions (two f64 lanes fill an SSE2 register).
//!
//! Each operation is the one glam's `DVec3` performs, in the same order
//! (`dot` is (x x' + y y') + z z', `length` the square root of `dot`), and
//! there are no fused multiply-adds, so lane i of a result has the bits of
//! the scalar computation on lane i's inputs. Lanes never mix.

// Lane loops index several arrays by the same lane, which is what reads as
// lane arithmetic (and what the vectoriser expects).
#![allow(clippy::needless_range_loop)]

use std::ops::{Add, Div, Mul, Sub};

use glam::DVec3;

/// One number per lane.
#[derive(Clone, Copy, Debug)]
pub(super) struct F<const N: usize>(pub [f64; N]);

impl<const N: usize> F<N> {
    #[inline(always)]
    pub fn splat(x: f64) -> Self {
        Self([x; N])
    }

    /// `f` on every lane.
    #[inline(always)]
    pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut out = [0.0; N];
        for i in 0..N {
            out[i] = f(self.0[i]);
        }
        Self(out)
    }

    #[inline(always)]
    pub fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }

    #[inline(always)]
    pub fn lt(self, rhs: Self) -> Mask<N> {
        self.compare(rhs, |a, b| a < b)
    }

    #[inline(always)]
    pub fn le(self, rhs: Self) -> Mask<N> {
        self.compare(rhs, |a, b| a <= b)
    }

    #[inline(always)]
    pub fn ge(self, rhs: Self) -> Mask<N> {
        self.compare(rhs, |a, b| a >= b)
    }

    #[inline(always)]
    fn compare(self, rhs: Self, f: impl Fn(f64, f64) -> bool) -> Mask<N> {
        let mut out = [false; N];
        for i in 0..N {
            out[i] = f(self.0[i], rhs.0[i]);
        }
        Mask(out)
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const N: usize> $tr for F<N> {
            type Output = F<N>;
            #[inline(always)]
            fn $f(self, rhs: F<N>) -> F<N> {
                let mut out = [0.0; N];
                for i in 0..N {
                    out[i] = self.0[i] $op rhs.0[i];
                }
                F(out)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

/// One truth value per lane.
#[derive(Clone, Copy, Debug)]
pub(super) struct Mask<const N: usize>(pub [bool; N]);

impl<const N: usize> Mask<N> {
    #[inline(always)]
    pub fn any(self) -> bool {
        self.0.contains(&true)
    }

    #[inline(always)]
    pub fn not(self) -> Self {
        Self(self.0.map(|m| !m))
    }

    #[inline(always)]
    pub fn and(self, o: Self) -> Self {
        let mut out = [false; N];
        for i in 0..N {
            out[i] = self.0[i] && o.0[i];
        }
        Self(out)
    }

    /// `x` where true, +0 where false.
    #[inline(always)]
    pub fn select(self, x: F<N>) -> F<N> {
        let mut out = [0.0; N];
        for i in 0..N {
            // All ones or all zeros: a bitwise choice, without a branch.
            let keep = u64::from(self.0[i]).wrapping_neg();
            out[i] = f64::from_bits(x.0[i].to_bits() & keep);
        }
        F(out)
    }

    /// `x` where true, `y` where false.
    #[inline(always)]
    pub fn select_or(self, x: F<N>, y: F<N>) -> F<N> {
        let mut out = [0.0; N];
        for i in 0..N {
            let keep = u64::from(self.0[i]).wrapping_neg();
            out[i] = f64::from_bits((x.0[i].to_bits() & keep) | (y.0[i].to_bits() & !keep));
        }
        F(out)
    }
}

/// One 3-vector per lane, each component in lanes of its own.
#[derive(Clone, Copy, Debug)]
pub(super) struct V<const N: usize> {
    pub x: F<N>,
    pub y: F<N>,
    pub z: F<N>,
}

impl<const N: usize> V<N> {
    pub const ZERO: Self = Self {
        x: F([0.0; N]),
        y: F([0.0; N]),
        z: F([0.0; N]),
    };

    /// Lane i holds `points[i]`.
    #[inline(always)]
    pub fn gather(points: [DVec3; N]) -> Self {
        Self {
            x: F(points.map(|p| p.x)),
            y: F(points.map(|p| p.y)),
            z: F(points.map(|p| p.z)),
        }
    }

    /// `p` in every lane.
    #[inline(always)]
    pub fn splat(p: DVec3) -> Self {
        Self {
            x: F::splat(p.x),
            y: F::splat(p.y),
            z: F::splat(p.z),
        }
    }

    #[cfg(test)]
    pub fn lane(&self, i: usize) -> DVec3 {
        DVec3::new(self.x.0[i], self.y.0[i], self.z.0[i])
    }

    /// Each component times `s` (glam's `DVec3 * f64` and `f64 * DVec3`).
    #[inline(always)]
    pub fn scale(self, s: F<N>) -> Self {
        Self {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }

    /// Each component over `s` (glam's `DVec3 / f64`).
    #[inline(always)]
    pub fn over(self, s: F<N>) -> Self {
        Self {
            x: self.x / s,
            y: self.y / s,
            z: self.z / s,
        }
    }

    #[inline(always)]
    pub fn dot(self, o: Self) -> F<N> {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    #[inline(always)]
    pub fn length_squared(self) -> F<N> {
        self.dot(self)
    }

    #[inline(always)]
    pub fn distance(self, o: Self) -> F<N> {
        (self - o).length_squared().sqrt()
    }

    #[inline(always)]
    pub fn distance_squared_to(self, p: DVec3) -> F<N> {
        (self - V::splat(p)).length_squared()
    }

    /// Zero in the lanes where `m` is true.
    #[inline(always)]
    pub fn zero_where(mut self, m: Mask<N>) -> Self {
        for i in 0..N {
            if m.0[i] {
                self.x.0[i] = 0.0;
                self.y.0[i] = 0.0;
                self.z.0[i] = 0.0;
            }
        }
        self
    }

    /// Lane-wise `x` where `m` is true, `y` where false.
    #[inline(always)]
    pub fn select_or(m: Mask<N>, x: Self, y: Self) -> Self {
        Self {
            x: m.select_or(x.x, y.x),
            y: m.select_or(x.y, y.y),
            z: m.select_or(x.z, y.z),
        }
    }
}

impl<const N: usize> Add for V<N> {
    type Output = V<N>;
    #[inline(always)]
    fn add(self, o: V<N>) -> V<N> {
        V {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}

impl<const N: usize> Sub for V<N> {
    type Output = V<N>;
    #[inline(always)]
    fn sub(self, o: V<N>) -> V<N> {
        V {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_give_glams_bits_lane_by_lane() {
        let a = [DVec3::new(0.1, -2.3, 7.7), DVec3::new(1e-3, 5.5, -0.25)];
        let b = [DVec3::new(3.3, 0.7, -1.9), DVec3::new(-4.0, 2.2, 9.1)];
        let (va, vb) = (V::gather(a), V::gather(b));
        let s = F([0.3, 7.0]);
        for i in 0..2 {
            assert_eq!(va.dot(vb).0[i].to_bits(), a[i].dot(b[i]).to_bits());
            assert_eq!(va.distance(vb).0[i].to_bits(), a[i].distance(b[i]).to_bits());
            assert_eq!((va + vb).scale(s).lane(i), (a[i] + b[i]) * s.0[i]);
            assert_eq!((va - vb).over(s).lane(i), (a[i] - b[i]) / s.0[i]);
            assert_eq!(va.distance_squared_to(b[1]).0[i], a[i].distance_squared(b[1]));
        }
        let m = F([1.0, 3.0]).lt(F([2.0, 2.0]));
        assert_eq!(m.0, [true, false]);
        assert_eq!(m.select(F([5.0, 6.0])).0, [5.0, 0.0]);
        assert_eq!(m.not().and(Mask([true, true])).0, [false, true]);
    }
}
