//! Small exact rationals for coefficients and the linear algebra of trig arguments.

use std::cmp::Ordering;
use std::fmt;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// A rational number `num/den` in lowest terms with `den > 0`. Its `Debug` form is `num/den`
/// (the equations' fingerprint is taken over it, so it does not follow the type's name).
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rational {
    num: i128,
    den: i128,
}

impl fmt::Debug for Rational {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.num, self.den)
    }
}

fn gcd(mut a: i128, mut b: i128) -> i128 {
    a = a.abs();
    b = b.abs();
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

impl Rational {
    /// Zero.
    pub const ZERO: Rational = Rational { num: 0, den: 1 };
    /// One.
    pub const ONE: Rational = Rational { num: 1, den: 1 };

    /// `num/den`, normalised. Panics if `den == 0` (an internal invariant).
    pub fn new(num: i128, den: i128) -> Rational {
        assert!(den != 0, "zero denominator");
        let g = gcd(num, den).max(1);
        let s = if den < 0 { -1 } else { 1 };
        Rational { num: s * num / g, den: s * den / g }
    }

    /// An integer.
    pub fn int(n: i64) -> Rational {
        Rational { num: n.into(), den: 1 }
    }

    /// Numerator.
    pub fn num(self) -> i128 {
        self.num
    }

    /// Denominator (positive).
    pub fn den(self) -> i128 {
        self.den
    }

    /// Whether this is zero.
    pub fn is_zero(self) -> bool {
        self.num == 0
    }

    /// Whether this is an integer.
    pub fn is_integer(self) -> bool {
        self.den == 1
    }

    /// Nearest `f64`.
    pub fn to_f64(self) -> f64 {
        self.num as f64 / self.den as f64
    }

    /// The exact rational value of a finite `f64` (every finite float is a dyadic
    /// rational), if it fits in `i128`.
    pub fn from_f64(v: f64) -> Option<Rational> {
        if !v.is_finite() {
            return None;
        }
        if v == v.trunc() && v.abs() < 1e30 {
            return Some(Rational::new(v as i128, 1));
        }
        // Decimal literals such as 0.381 are meant as decimals: use the shortest
        // round-trip decimal representation rather than the binary expansion.
        let s = format!("{v}");
        let (int_part, frac) = s.split_once('.')?;
        let digits = frac.len() as u32;
        let den = 10i128.checked_pow(digits)?;
        let sign = if int_part.starts_with('-') { -1 } else { 1 };
        let whole: i128 = int_part.trim_start_matches('-').parse().ok()?;
        let f: i128 = frac.parse().ok()?;
        Some(Rational::new(sign * (whole.checked_mul(den)? + f), den))
    }

    /// A finite `f64` as a decimal fraction whose denominator fits Symbolica's machine-size
    /// rationals: [`Rational::from_f64`] when its denominator is at most `1e18`, else `v` rounded to
    /// `1e-18` (rounding-level; the 64-point Gauss rule's small weights have 19 decimals). A
    /// non-finite `v` gives 0.
    pub fn nearest(v: f64) -> Rational {
        const DEN: i128 = 1_000_000_000_000_000_000;
        if !v.is_finite() {
            return Rational::ZERO;
        }
        Rational::from_f64(v).filter(|q| q.den <= DEN).unwrap_or_else(|| Rational::new((v * DEN as f64).round() as i128, DEN))
    }
}

impl Add for Rational {
    type Output = Rational;
    fn add(self, o: Rational) -> Rational {
        Rational::new(self.num * o.den + o.num * self.den, self.den * o.den)
    }
}

impl Sub for Rational {
    type Output = Rational;
    fn sub(self, o: Rational) -> Rational {
        self + (-o)
    }
}

impl Neg for Rational {
    type Output = Rational;
    fn neg(self) -> Rational {
        Rational { num: -self.num, den: self.den }
    }
}

impl Mul for Rational {
    type Output = Rational;
    fn mul(self, o: Rational) -> Rational {
        Rational::new(self.num * o.num, self.den * o.den)
    }
}

impl Div for Rational {
    type Output = Rational;
    fn div(self, o: Rational) -> Rational {
        Rational::new(self.num * o.den, self.den * o.num)
    }
}

impl PartialOrd for Rational {
    fn partial_cmp(&self, o: &Rational) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

impl Ord for Rational {
    fn cmp(&self, o: &Rational) -> Ordering {
        (self.num * o.den).cmp(&(o.num * self.den))
    }
}

impl fmt::Display for Rational {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.den == 1 { write!(f, "{}", self.num) } else { write!(f, "{}/{}", self.num, self.den) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arithmetic_and_decimals() {
        assert_eq!(Rational::new(2, -4), Rational::new(-1, 2));
        assert_eq!(Rational::new(1, 3) + Rational::new(1, 6), Rational::new(1, 2));
        assert_eq!(Rational::from_f64(0.381), Some(Rational::new(381, 1000)));
        assert_eq!(Rational::from_f64(-7.362), Some(Rational::new(-7362, 1000)));
        assert_eq!(Rational::from_f64(2.0), Some(Rational::int(2)));
        assert!(Rational::new(1, 3) < Rational::new(1, 2));
    }
}
