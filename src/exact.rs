//! Exact rational numbers for the plane decomposition and its plans,
//! without the greatest-common-divisor reduction after every operation
//! that `BigRational` performs and that dominated their cost: numerator
//! and denominator are kept as computed, with only common factors of two
//! removed (every input is a binary fraction, so most of them are). The
//! computations that use them are of bounded depth, so sizes stay bounded.
//! Reduced only when printed.

use std::cmp::Ordering;
use std::ops::{Add, Div, Mul, Neg, Sub};

use num_bigint::{BigInt, Sign};
use num_rational::BigRational;
use num_traits::{ToPrimitive, Zero};

/// An exact rational `n / d`, with `d > 0`.
#[derive(Clone, Debug)]
pub struct Frac {
    n: BigInt,
    d: BigInt,
}

impl Frac {
    fn new(mut n: BigInt, mut d: BigInt) -> Frac {
        assert!(!d.is_zero(), "division by zero in exact arithmetic");
        if d.sign() == Sign::Minus {
            n = -n;
            d = -d;
        }
        if n.is_zero() {
            return Frac {
                n,
                d: BigInt::from(1),
            };
        }
        let twos = n
            .trailing_zeros()
            .unwrap_or(0)
            .min(d.trailing_zeros().unwrap_or(0));
        if twos > 0 {
            n >>= twos;
            d >>= twos;
        }
        Frac { n, d }
    }

    /// The exact value of a finite number.
    pub fn from_f64(x: f64) -> Option<Frac> {
        if !x.is_finite() {
            return None;
        }
        let (mantissa, exponent, sign) = num_traits::float::FloatCore::integer_decode(x);
        let mut n = BigInt::from(mantissa) * i64::from(sign);
        let mut d = BigInt::from(1);
        if exponent >= 0 {
            n <<= exponent as usize;
        } else {
            d <<= (-exponent) as usize;
        }
        Some(Frac::new(n, d))
    }

    /// An integer.
    pub fn integer(i: i64) -> Frac {
        Frac {
            n: BigInt::from(i),
            d: BigInt::from(1),
        }
    }

    /// Zero.
    pub fn zero() -> Frac {
        Frac::integer(0)
    }

    /// One.
    pub fn one() -> Frac {
        Frac::integer(1)
    }

    /// Whether it is 0.
    pub fn is_zero(&self) -> bool {
        self.n.is_zero()
    }

    /// Whether it is above 0.
    pub fn is_positive(&self) -> bool {
        self.n.sign() == Sign::Plus
    }

    /// Whether it is below 0.
    pub fn is_negative(&self) -> bool {
        self.n.sign() == Sign::Minus
    }

    /// A floating-point number within a few units in the last place (NaN
    /// when out of range).
    pub fn to_f64(&self) -> f64 {
        match (self.n.to_f64(), self.d.to_f64()) {
            (Some(n), Some(d)) if n.is_finite() && d.is_finite() => n / d,
            _ => self.reduced().to_f64().unwrap_or(f64::NAN),
        }
    }

    /// The same number in lowest terms.
    pub fn reduced(&self) -> BigRational {
        BigRational::new(self.n.clone(), self.d.clone())
    }
}

impl std::str::FromStr for Frac {
    type Err = ();

    /// `p/q` or `p`, in decimal integers.
    fn from_str(s: &str) -> Result<Frac, ()> {
        let r: BigRational = s.parse().map_err(|_| ())?;
        Ok(Frac::new(r.numer().clone(), r.denom().clone()))
    }
}

impl std::fmt::Display for Frac {
    /// In lowest terms, `p/q` or `p`.
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{}", self.reduced())
    }
}

impl Ord for Frac {
    fn cmp(&self, other: &Frac) -> Ordering {
        if self.d == other.d {
            return self.n.cmp(&other.n);
        }
        (&self.n * &other.d).cmp(&(&other.n * &self.d))
    }
}

impl PartialOrd for Frac {
    fn partial_cmp(&self, other: &Frac) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl PartialEq for Frac {
    fn eq(&self, other: &Frac) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Frac {}

impl Add<&Frac> for &Frac {
    type Output = Frac;
    fn add(self, b: &Frac) -> Frac {
        if self.d == b.d {
            return Frac::new(&self.n + &b.n, self.d.clone());
        }
        Frac::new(&self.n * &b.d + &b.n * &self.d, &self.d * &b.d)
    }
}

impl Sub<&Frac> for &Frac {
    type Output = Frac;
    fn sub(self, b: &Frac) -> Frac {
        if self.d == b.d {
            return Frac::new(&self.n - &b.n, self.d.clone());
        }
        Frac::new(&self.n * &b.d - &b.n * &self.d, &self.d * &b.d)
    }
}

impl Mul<&Frac> for &Frac {
    type Output = Frac;
    fn mul(self, b: &Frac) -> Frac {
        Frac::new(&self.n * &b.n, &self.d * &b.d)
    }
}

impl Div<&Frac> for &Frac {
    type Output = Frac;
    fn div(self, b: &Frac) -> Frac {
        Frac::new(&self.n * &b.d, &self.d * &b.n)
    }
}

impl Neg for &Frac {
    type Output = Frac;
    fn neg(self) -> Frac {
        Frac {
            n: -&self.n,
            d: self.d.clone(),
        }
    }
}

impl Neg for Frac {
    type Output = Frac;
    fn neg(self) -> Frac {
        Frac {
            n: -self.n,
            d: self.d,
        }
    }
}

/// The owned and mixed forms of an operator, through the borrowed one.
macro_rules! forward {
    ($op:ident, $f:ident) => {
        impl $op<Frac> for Frac {
            type Output = Frac;
            fn $f(self, b: Frac) -> Frac {
                (&self).$f(&b)
            }
        }
        impl $op<&Frac> for Frac {
            type Output = Frac;
            fn $f(self, b: &Frac) -> Frac {
                (&self).$f(b)
            }
        }
        impl $op<Frac> for &Frac {
            type Output = Frac;
            fn $f(self, b: Frac) -> Frac {
                self.$f(&b)
            }
        }
    };
}

forward!(Add, add);
forward!(Sub, sub);
forward!(Mul, mul);
forward!(Div, div);

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn ratio(x: f64) -> BigRational {
        BigRational::from_float(x).unwrap()
    }

    proptest! {
        /// Every operation agrees with `BigRational` (written apart, reducing always).
        #[test]
        fn agrees_with_big_rational(a in -1e6..1e6f64, b in -1e6..1e6f64, c in 1e-300..1e300f64) {
            let (x, y, z) = (Frac::from_f64(a).unwrap(), Frac::from_f64(b).unwrap(), Frac::from_f64(c).unwrap());
            let (p, q, r) = (ratio(a), ratio(b), ratio(c));
            prop_assert_eq!((&x + &y).reduced(), &p + &q);
            prop_assert_eq!((&x - &y).reduced(), &p - &q);
            prop_assert_eq!((&x * &z).reduced(), &p * &r);
            prop_assert_eq!((&x / &z).reduced(), &p / &r);
            prop_assert_eq!(x.cmp(&y), p.cmp(&q));
            let (near, nearest) = (((&x + &y) * &z).to_f64(), ((&p + &q) * &r).to_f64().unwrap());
            prop_assert!((near - nearest).abs() <= 4.0 * f64::EPSILON * nearest.abs());
            prop_assert_eq!(x.to_string().parse::<Frac>().unwrap(), x);
        }
    }
}
