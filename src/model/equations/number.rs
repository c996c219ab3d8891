//! The number types a tape is evaluated over ([`super::tape::Tape::run`]): `f64` with the
//! functions of [`crate::math`] (the same bits as the native plants' `f`), any `num-dual`
//! number ([`Ad`], the types the core differentiates the closed loop with), and
//! [`Tangent`], forward-mode derivatives along `N` directions over [`crate::math`], for the
//! exact `H = df/d(sigma u)` at the cost of one pass (eq. 3: `df/du = H diag(sigma)`,
//! `df/dsigma = H diag(u)`).

use std::ops::{Add, Div, Mul, Neg, Sub};

use num_dual::DualNum;

use crate::math;

/// What the evaluator needs of a number.
pub trait Number:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    /// A constant (no derivatives).
    fn constant(v: f64) -> Self;
    /// The real part.
    fn re(&self) -> f64;
    /// `1 / self`.
    fn recip(self) -> Self;
    /// `(sin self, cos self)`, self in rad.
    fn sin_cos(self) -> (Self, Self);
    /// `tan self`, self in rad.
    fn tan(self) -> Self;
    /// `e^self`.
    fn exp(self) -> Self;
    /// The natural logarithm.
    fn ln(self) -> Self;
    /// The square root.
    fn sqrt(self) -> Self;
    /// The hyperbolic tangent.
    fn tanh(self) -> Self;
    /// `atan2(self, x)`, the angle of the point `(x, self)`.
    fn atan2(self, x: Self) -> Self;
    /// `self^p` for a constant `p`.
    fn powf(self, p: f64) -> Self;
    /// `self^p` for a variable `p`.
    fn powd(self, p: Self) -> Self;

    /// `|self|`: the branch of the sign (at 0, the positive one).
    #[inline]
    fn abs(self) -> Self {
        if self.re() < 0.0 {
            -self
        } else {
            self
        }
    }

    /// The smaller of the two by real part (the first when equal).
    #[inline]
    fn min(self, other: Self) -> Self {
        if other.re() < self.re() {
            other
        } else {
            self
        }
    }

    /// The larger of the two by real part (the first when equal).
    #[inline]
    fn max(self, other: Self) -> Self {
        if other.re() > self.re() {
            other
        } else {
            self
        }
    }

    /// `self^n` for a constant integer `n`, by repeated squaring (`x^2` is `x * x`, as a
    /// native plant writes it).
    #[inline]
    fn powi(self, n: i32) -> Self {
        let mut base = self;
        let mut k = n.unsigned_abs();
        let mut acc: Option<Self> = None;
        while k > 0 {
            if k & 1 == 1 {
                acc = Some(acc.map_or(base, |a| a * base));
            }
            k >>= 1;
            if k > 0 {
                base = base * base;
            }
        }
        let positive = acc.unwrap_or(Self::constant(1.0));
        if n < 0 {
            positive.recip()
        } else {
            positive
        }
    }
}

impl Number for f64 {
    #[inline]
    fn constant(v: f64) -> Self {
        v
    }
    #[inline]
    fn re(&self) -> f64 {
        *self
    }
    #[inline]
    fn recip(self) -> Self {
        1.0 / self
    }
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        math::sin_cos(self)
    }
    #[inline]
    fn tan(self) -> Self {
        math::tan(self)
    }
    #[inline]
    fn exp(self) -> Self {
        math::exp(self)
    }
    #[inline]
    fn ln(self) -> Self {
        math::ln(self)
    }
    #[inline]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline]
    fn tanh(self) -> Self {
        math::tanh(self)
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        math::atan2(self, x)
    }
    #[inline]
    fn powf(self, p: f64) -> Self {
        math::powf(self, p)
    }
    #[inline]
    fn powd(self, p: Self) -> Self {
        math::powf(self, p)
    }
}

/// A `num-dual` number as a [`Number`]: its own functions, as a native plant's `rhs` over
/// the same type calls them.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(transparent)]
pub struct Ad<D>(pub D);

macro_rules! forward_binary {
    ($($trait:ident $method:ident),*) => {$(
        impl<D: DualNum<Primitive = f64> + Copy> $trait for Ad<D> {
            type Output = Self;
            #[inline]
            fn $method(self, o: Self) -> Self {
                Ad(self.0.$method(o.0))
            }
        }
    )*};
}
forward_binary!(Add add, Sub sub, Mul mul, Div div);

impl<D: DualNum<Primitive = f64> + Copy> Neg for Ad<D> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Ad(-self.0)
    }
}

impl<D: DualNum<Primitive = f64> + Copy> Number for Ad<D> {
    #[inline]
    fn constant(v: f64) -> Self {
        Ad(D::from(v))
    }
    #[inline]
    fn re(&self) -> f64 {
        self.0.re()
    }
    #[inline]
    fn recip(self) -> Self {
        Ad(self.0.recip())
    }
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.0.sin_cos();
        (Ad(s), Ad(c))
    }
    #[inline]
    fn tan(self) -> Self {
        Ad(self.0.tan())
    }
    #[inline]
    fn exp(self) -> Self {
        Ad(self.0.exp())
    }
    #[inline]
    fn ln(self) -> Self {
        Ad(self.0.ln())
    }
    #[inline]
    fn sqrt(self) -> Self {
        Ad(self.0.sqrt())
    }
    #[inline]
    fn tanh(self) -> Self {
        Ad(self.0.tanh())
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        Ad(self.0.atan2(x.0))
    }
    #[inline]
    fn powf(self, p: f64) -> Self {
        Ad(self.0.powf(p))
    }
    #[inline]
    fn powd(self, p: Self) -> Self {
        Ad(self.0.powd(p.0))
    }
}

/// A value and its derivatives along `N` directions, over [`crate::math`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tangent<const N: usize> {
    /// The value.
    pub v: f64,
    /// Its derivative along each direction.
    pub d: [f64; N],
}

impl<const N: usize> Tangent<N> {
    /// The `i`-th of `N` variables at `v`.
    #[inline]
    pub fn variable(v: f64, i: usize) -> Self {
        let mut d = [0.0; N];
        d[i] = 1.0;
        Self { v, d }
    }

    /// The chain rule: value `v`, derivative `scale` times this one's.
    #[inline]
    fn chain(self, v: f64, scale: f64) -> Self {
        Self { v, d: self.d.map(|d| d * scale) }
    }
}

impl<const N: usize> Add for Tangent<N> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Self { v: self.v + o.v, d: std::array::from_fn(|k| self.d[k] + o.d[k]) }
    }
}

impl<const N: usize> Sub for Tangent<N> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Self { v: self.v - o.v, d: std::array::from_fn(|k| self.d[k] - o.d[k]) }
    }
}

impl<const N: usize> Mul for Tangent<N> {
    type Output = Self;
    /// The product rule.
    #[allow(clippy::suspicious_arithmetic_impl)]
    #[inline]
    fn mul(self, o: Self) -> Self {
        Self { v: self.v * o.v, d: std::array::from_fn(|k| self.d[k] * o.v + self.v * o.d[k]) }
    }
}

impl<const N: usize> Div for Tangent<N> {
    type Output = Self;
    /// The quotient rule.
    #[allow(clippy::suspicious_arithmetic_impl)]
    #[inline]
    fn div(self, o: Self) -> Self {
        let inv = 1.0 / o.v;
        let q = self.v * inv;
        Self { v: self.v / o.v, d: std::array::from_fn(|k| (self.d[k] - q * o.d[k]) * inv) }
    }
}

impl<const N: usize> Neg for Tangent<N> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self { v: -self.v, d: self.d.map(|d| -d) }
    }
}

impl<const N: usize> Number for Tangent<N> {
    #[inline]
    fn constant(v: f64) -> Self {
        Self { v, d: [0.0; N] }
    }
    #[inline]
    fn re(&self) -> f64 {
        self.v
    }
    #[inline]
    fn recip(self) -> Self {
        let r = 1.0 / self.v;
        self.chain(r, -r * r)
    }
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = math::sin_cos(self.v);
        (self.chain(s, c), self.chain(c, -s))
    }
    #[inline]
    fn tan(self) -> Self {
        let t = math::tan(self.v);
        self.chain(t, 1.0 + t * t)
    }
    #[inline]
    fn exp(self) -> Self {
        let e = math::exp(self.v);
        self.chain(e, e)
    }
    #[inline]
    fn ln(self) -> Self {
        self.chain(math::ln(self.v), 1.0 / self.v)
    }
    #[inline]
    fn sqrt(self) -> Self {
        let r = self.v.sqrt();
        self.chain(r, 0.5 / r)
    }
    #[inline]
    fn tanh(self) -> Self {
        let t = math::tanh(self.v);
        self.chain(t, 1.0 - t * t)
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        let r2 = x.v * x.v + self.v * self.v;
        Self { v: math::atan2(self.v, x.v), d: std::array::from_fn(|k| (x.v * self.d[k] - self.v * x.d[k]) / r2) }
    }
    #[inline]
    fn powf(self, p: f64) -> Self {
        self.chain(math::powf(self.v, p), p * math::powf(self.v, p - 1.0))
    }
    #[inline]
    fn powd(self, p: Self) -> Self {
        let v = math::powf(self.v, p.v);
        let (dx, dp) = (p.v * math::powf(self.v, p.v - 1.0), v * math::ln(self.v));
        Self { v, d: std::array::from_fn(|k| dx * self.d[k] + if p.d[k] == 0.0 { 0.0 } else { dp * p.d[k] }) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual64;

    /// Every function's derivative agrees between `Tangent` (over `crate::math`) and
    /// `num-dual` (over the platform's library) to rounding.
    #[test]
    fn tangent_agrees_with_num_dual() {
        fn both<T: Number>(x: T, y: T) -> [T; 13] {
            let (s, c) = x.sin_cos();
            [
                s,
                c,
                x.tan(),
                x.exp(),
                x.ln(),
                x.sqrt(),
                x.tanh(),
                x.atan2(y),
                x.powf(1.7),
                x.powd(y),
                x.powi(-3),
                x.abs() * y.min(x) + x.max(y),
                x * y / (x - y) + x.recip(),
            ]
        }
        for (x, y) in [(0.7, 1.3), (2.5, -0.4), (0.01, 3.0)] {
            let t = both(Tangent::<2>::variable(x, 0), Tangent::<2>::variable(y, 1));
            let dx = both(Ad(Dual64::new(x, 1.0)), Ad(Dual64::from(y)));
            let dy = both(Ad(Dual64::from(x)), Ad(Dual64::new(y, 1.0)));
            for k in 0..t.len() {
                let close = |a: f64, b: f64| (a - b).abs() <= 1e-14 * (1.0 + b.abs());
                assert!(close(t[k].v, dx[k].0.re), "value {k} at ({x}, {y})");
                assert!(close(t[k].d[0], dx[k].0.eps), "d/dx {k} at ({x}, {y}): {} vs {}", t[k].d[0], dx[k].0.eps);
                assert!(close(t[k].d[1], dy[k].0.eps), "d/dy {k} at ({x}, {y}): {} vs {}", t[k].d[1], dy[k].0.eps);
            }
        }
    }
}
