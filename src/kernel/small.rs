//! An exact integer fast path for `orient3d` on rational points with small
//! homogeneous coordinates (used by the hull builder, whose input is often
//! small integers or small fractions).
//!
//! A point `(X/W, Y/W, Z/W)` with integers `|X|, |Y|, |Z|, W < 2^30`
//! (`W > 0` the least common denominator) is kept as `(X, Y, Z, W)`. For
//! four such points the orientation is minus the sign of the 4x4
//! determinant of the rows `(X, Y, Z, W)` (the rows scale `(x, y, z, 1)` by
//! positive factors, which keeps the sign), evaluated exactly: 2x2 minors
//! stay below 2^61 in `i64`, their six products below 2^125 in `i128`.

use super::{Point3, Rational, Sign};
use num_integer::Integer;
use num_traits::{Signed, ToPrimitive};
use std::cmp::Ordering;

/// Bound on the homogeneous integer coordinates.
const SMALL: i64 = 1 << 30;

/// A rational point in small homogeneous integer form.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SmallPoint([i64; 4]);

impl SmallPoint {
    /// The small form of `p`, when all of `|X|, |Y|, |Z|, W` are below 2^30.
    pub fn of(p: &Point3<Rational>) -> Option<SmallPoint> {
        let w = p.x.denom().lcm(p.y.denom()).lcm(p.z.denom());
        let mut out = [0i64; 4];
        for (k, c) in [&p.x, &p.y, &p.z].into_iter().enumerate() {
            let v = (c.numer() * (&w / c.denom())).to_i64()?;
            if v.abs() >= SMALL {
                return None;
            }
            out[k] = v;
        }
        let w = w.abs().to_i64()?;
        if w >= SMALL {
            return None;
        }
        out[3] = w;
        Some(SmallPoint(out))
    }

    /// The exact `orient3d(a, b, c, d)` (positive when `d` is on the side
    /// of the plane `(a, b, c)` given by the right-hand rule).
    pub fn orient3d(a: &SmallPoint, b: &SmallPoint, c: &SmallPoint, d: &SmallPoint) -> Sign {
        match det4(a.0, b.0, c.0, d.0).cmp(&0) {
            Ordering::Less => Sign::Positive,
            Ordering::Equal => Sign::Zero,
            Ordering::Greater => Sign::Negative,
        }
    }
}

/// Exact determinant of the 4x4 matrix with the given rows, entries below
/// 2^30 in magnitude (Laplace expansion by the 2x2 minors of rows 0-1 and 2-3).
fn det4(r0: [i64; 4], r1: [i64; 4], r2: [i64; 4], r3: [i64; 4]) -> i128 {
    let m = |p: [i64; 4], q: [i64; 4], j: usize, k: usize| p[j] * q[k] - p[k] * q[j];
    let s = |j, k| m(r0, r1, j, k) as i128;
    let c = |j, k| m(r2, r3, j, k) as i128;
    s(0, 1) * c(2, 3) - s(0, 2) * c(1, 3) + s(0, 3) * c(1, 2) + s(1, 2) * c(0, 3)
        - s(1, 3) * c(0, 2)
        + s(2, 3) * c(0, 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::orient3d;
    use crate::kernel::test_values::q;

    #[test]
    fn det4_orientation_sign() {
        let e = |x, y, z| [x, y, z, 1];
        // orient3d(0, e1, e2, e3) = +1, so the determinant is negative.
        assert_eq!(det4(e(0, 0, 0), e(1, 0, 0), e(0, 1, 0), e(0, 0, 1)), -1);
        let big = SMALL - 1;
        let v = det4(
            [big, -big, big, big],
            [-big, big, big, big],
            [big, big, -big, big],
            [-big, -big, -big, big],
        );
        assert!(v != 0);
    }

    #[test]
    fn agrees_with_the_exact_predicate() {
        // Small fractions, including coplanar quadruples and the bound.
        let mut rng = crate::rng::SplitMix64(0x9e3779b97f4a7c15);
        let mut next = |m: i64| rng.within(m);
        for round in 0..2000 {
            let m = if round % 2 == 0 { 4 } else { 1 << 20 };
            let mut pts = Vec::new();
            for _ in 0..4 {
                let d = next(6).abs() + 1;
                pts.push(Point3::new(q(next(m), d), q(next(m), d), q(next(m), 1)));
            }
            if round % 5 == 0 {
                // d = a + (b - a) + (c - a): coplanar.
                let (a, b, c) = (&pts[0], &pts[1], &pts[2]);
                pts[3] = Point3::new(&b.x + &c.x - &a.x, &b.y + &c.y - &a.y, &b.z + &c.z - &a.z);
            }
            let small: Vec<Option<SmallPoint>> = pts.iter().map(SmallPoint::of).collect();
            if let [Some(a), Some(b), Some(c), Some(d)] = small[..] {
                assert_eq!(
                    SmallPoint::orient3d(&a, &b, &c, &d),
                    orient3d(&pts[0], &pts[1], &pts[2], &pts[3]),
                    "{pts:?}"
                );
            }
        }
        assert!(SmallPoint::of(&Point3::new(q(1 << 30, 1), q(0, 1), q(0, 1))).is_none());
        assert!(SmallPoint::of(&Point3::new(q(1, 1 << 30), q(0, 1), q(0, 1))).is_none());
    }
}
