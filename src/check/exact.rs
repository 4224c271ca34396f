//! Exact arithmetic on the written doubles.

use num_bigint::{BigInt, Sign};
use num_rational::BigRational;

use crate::geometry::Point;

/// An exact dyadic rational `m·2^e`. Every finite double is one, and sums,
/// differences and products of them stay dyadic, so squared distances
/// between written doubles are computed here with no rounding at all.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Dyadic {
    m: BigInt,
    e: i64,
}

impl Dyadic {
    /// The exact value of a finite double.
    pub(super) fn from_f64(x: f64) -> Dyadic {
        debug_assert!(x.is_finite());
        let bits = x.to_bits();
        let exponent = ((bits >> 52) & 0x7ff) as i64;
        let fraction = bits & ((1 << 52) - 1);
        let (m, e) =
            if exponent == 0 { (fraction, -1074) } else { (fraction | 1 << 52, exponent - 1075) };
        let m = BigInt::from(m);
        Dyadic { m: if bits >> 63 == 1 { -m } else { m }, e }
    }

    /// Both mantissas over the smaller exponent.
    fn aligned(&self, other: &Dyadic) -> (BigInt, BigInt, i64) {
        let e = self.e.min(other.e);
        (&self.m << (self.e - e) as u64, &other.m << (other.e - e) as u64, e)
    }

    pub(super) fn add(&self, other: &Dyadic) -> Dyadic {
        let (a, b, e) = self.aligned(other);
        Dyadic { m: a + b, e }
    }

    pub(super) fn sub(&self, other: &Dyadic) -> Dyadic {
        let (a, b, e) = self.aligned(other);
        Dyadic { m: a - b, e }
    }

    pub(super) fn mul(&self, other: &Dyadic) -> Dyadic {
        Dyadic { m: &self.m * &other.m, e: self.e + other.e }
    }

    /// The exact squared Euclidean distance between two points.
    pub(super) fn dist2(p: Point, q: Point) -> Dyadic {
        let dx = Dyadic::from_f64(p.x).sub(&Dyadic::from_f64(q.x));
        let dy = Dyadic::from_f64(p.y).sub(&Dyadic::from_f64(q.y));
        dx.mul(&dx).add(&dy.mul(&dy))
    }

    /// Is this strictly less than the rational `r`?
    pub(super) fn lt(&self, r: &BigRational) -> bool {
        // m·2^e < n/d with d > 0  ⇔  m·d·2^e < n.
        let lhs = &self.m * r.denom();
        if self.e >= 0 {
            (lhs << self.e as u64) < *r.numer()
        } else {
            lhs < (r.numer() << self.e.unsigned_abs())
        }
    }

    /// The same number as a rational.
    pub(super) fn to_ratio(&self) -> BigRational {
        if self.e >= 0 {
            BigRational::from_integer(&self.m << self.e as u64)
        } else {
            BigRational::new(self.m.clone(), BigInt::from(1) << self.e.unsigned_abs())
        }
    }

    /// The nearest double (ties to even), like Python's `float(Fraction)`.
    pub(super) fn to_f64(&self) -> f64 {
        let (sign, magnitude) = self.m.clone().into_parts();
        if magnitude.bits() == 0 {
            return 0.0;
        }
        let bits = magnitude.bits() as i64;
        // Exponent of the last mantissa bit of the result (subnormals stop at 2^-1074).
        let lsb = (bits - 53 + self.e).max(-1074);
        let drop = lsb - self.e;
        let mantissa = if drop <= 0 {
            u64::try_from(&(magnitude << drop.unsigned_abs())).expect("at most 53 bits")
        } else {
            let drop = drop as u64;
            let kept = u64::try_from(&(&magnitude >> drop)).expect("at most 53 bits");
            let half = magnitude.bit(drop - 1);
            let sticky = magnitude.trailing_zeros().is_some_and(|z| z < drop - 1);
            kept + u64::from(half && (sticky || kept & 1 == 1))
        };
        // mantissa ≤ 2^53 is exact as a double, and so is the scaling unless
        // it overflows.
        let value = if lsb > 1023 { f64::INFINITY } else { mantissa as f64 * pow2(lsb) };
        if sign == Sign::Minus {
            -value
        } else {
            value
        }
    }
}

/// 2^k as a double, for -1074 ≤ k ≤ 1023.
fn pow2(k: i64) -> f64 {
    if k >= -1022 {
        f64::from_bits(((k + 1023) as u64) << 52)
    } else {
        f64::from_bits(1 << (k + 1074))
    }
}

/// The exact value of a decimal written in the JSON number grammar
/// (`-?digits[.digits][(e|E)[+-]digits]`), as a world file's rules are:
/// `"0.0002"` is 1/5000 exactly, not the double nearest to it. `None` for
/// text that is not such a number, or whose exponent is absurdly large.
pub(super) fn decimal(text: &str) -> Option<BigRational> {
    let (negative, rest) = match text.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, text),
    };
    let (mantissa, exponent) = match rest.find(['e', 'E']) {
        Some(k) => (&rest[..k], rest[k + 1..].parse::<i64>().ok()?),
        None => (rest, 0),
    };
    let (int, frac) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    let digits_only = |s: &str| s.bytes().all(|b| b.is_ascii_digit());
    if int.is_empty() || !digits_only(int) || !digits_only(frac) || mantissa.ends_with('.') {
        return None;
    }
    let scale = exponent.checked_sub(i64::try_from(frac.len()).ok()?)?;
    if scale.unsigned_abs() > 100_000 {
        return None;
    }
    let mut n: BigInt = format!("{int}{frac}").parse().ok()?;
    if negative {
        n = -n;
    }
    let power = BigInt::from(10).pow(u32::try_from(scale.unsigned_abs()).ok()?);
    Some(if scale >= 0 { BigRational::from_integer(n * power) } else { BigRational::new(n, power) })
}
