//! The default methods of [`Scalar`], which a new kernel gets unless it
//! overrides them. Every kernel of the crate overrides some of them, so a
//! scalar that overrides nothing (`Plain`, rationals underneath) is run here
//! against the definitions in the trait's docs and against Shewchuk's
//! predicates (`robust`) on integer points, where those are exact.

use super::test_values::q;
use super::*;
use crate::rng::SplitMix64;

#[derive(Clone, Debug, PartialEq)]
struct Plain(Rational);

macro_rules! plain_operator {
    ($trait:ident, $method:ident, $op:tt) => {
        impl $trait for Plain {
            type Output = Plain;
            fn $method(self, o: Plain) -> Plain {
                Plain(self.0 $op o.0)
            }
        }
    };
}

plain_operator!(Add, add, +);
plain_operator!(Sub, sub, -);
plain_operator!(Mul, mul, *);
plain_operator!(Div, div, /);

impl Neg for Plain {
    type Output = Plain;
    fn neg(self) -> Plain {
        Plain(-self.0)
    }
}

impl Scalar for Plain {
    const EXACT: bool = true;
    const NAME: &'static str = "plain";
    own_probe!();
    fn zero() -> Plain {
        Plain(q(0, 1))
    }
    fn one() -> Plain {
        Plain(q(1, 1))
    }
    fn from_rational(r: &Rational) -> Plain {
        Plain(r.clone())
    }
    fn to_f64(&self) -> f64 {
        self.0.to_f64()
    }
    fn to_rational(&self) -> Option<Rational> {
        Some(self.0.clone())
    }
    fn sign(&self) -> Sign {
        self.0.sign()
    }
}

/// Small integers (so that binary64 predicates on them are exact), with
/// frequent ties and degenerate configurations.
fn ints(rng: &mut SplitMix64, n: usize) -> Vec<i64> {
    (0..n).map(|_| rng.within(6)).collect()
}

fn p(v: i64) -> Plain {
    Plain(q(v, 1))
}

#[test]
fn comparisons_order_like_the_rationals() {
    let mut rng = SplitMix64(0x0dd5);
    for _ in 0..500 {
        let v = ints(&mut rng, 2);
        let (a, b) = (p(v[0]), p(v[1]));
        assert_eq!(a.cmp_to(&b), v[0].cmp(&v[1]), "{v:?}");
        assert_eq!(max_of(a.clone(), b.clone()), p(v[0].max(v[1])));
        assert_eq!(min_of(a.clone(), b.clone()), p(v[0].min(v[1])));
        assert!(!a.apart(&b));
    }
}

#[test]
fn expressions_equal_their_definitions() {
    let mut rng = SplitMix64(0xe4e5);
    for _ in 0..500 {
        let v = ints(&mut rng, 7);
        let [a, b, c, d, e, f, g] = [v[0], v[1], v[2], v[3], v[4], v[5], v[6]];
        assert_eq!(Plain::det2(&p(a), &p(b), &p(c), &p(d)), p(a * d - b * c));
        let dot = a * d + b * e + c * f;
        assert_eq!(
            Plain::dot3([&p(a), &p(b), &p(c)], [&p(d), &p(e), &p(f)]),
            p(dot)
        );
        assert_eq!(Plain::mul_add(&p(a), &p(b), &p(c)), p(a + b * c));
        let s = Plain::dot3_minus_sign([&p(a), &p(b), &p(c)], [&p(d), &p(e), &p(f)], &p(g));
        assert_eq!(s.as_ordering(), dot.cmp(&g), "{v:?}");
    }
}

#[test]
fn orientations_agree_with_the_adaptive_predicates() {
    let mut rng = SplitMix64(0x0e1e);
    let c2 = |x: i64, y: i64| robust::Coord {
        x: x as f64,
        y: y as f64,
    };
    let c3 = |v: &[i64]| robust::Coord3D {
        x: v[0] as f64,
        y: v[1] as f64,
        z: v[2] as f64,
    };
    let (mut zero2, mut zero3) = (0, 0);
    for _ in 0..2000 {
        let v = ints(&mut rng, 12);
        let pt2 = |i: usize| Point2::new(p(v[i]), p(v[i + 1]));
        let s2 = Plain::orient2d(&pt2(0), &pt2(2), &pt2(4));
        let r2 = robust::orient2d(c2(v[0], v[1]), c2(v[2], v[3]), c2(v[4], v[5]));
        assert_eq!(s2, Sign::of_f64(r2), "{v:?}");
        zero2 += (s2 == Sign::Zero) as usize;
        let pt3 = |i: usize| Point3::new(p(v[i]), p(v[i + 1]), p(v[i + 2]));
        let s3 = Plain::orient3d(&pt3(0), &pt3(3), &pt3(6), &pt3(9));
        // The exact kernel decides integer points by the adaptive predicate.
        let r = |i: usize| Point3::new(q(v[i], 1), q(v[i + 1], 1), q(v[i + 2], 1));
        assert_eq!(s3, orient3d(&r(0), &r(3), &r(6), &r(9)), "{v:?}");
        let r3 = robust::orient3d(c3(&v[0..3]), c3(&v[3..6]), c3(&v[6..9]), c3(&v[9..12]));
        // robust's orient3d is positive when d is below the plane of
        // a, b, c (counter-clockwise seen from above): the opposite sign.
        assert_eq!(s3, Sign::of_f64(r3).flip(), "{v:?}");
        zero3 += (s3 == Sign::Zero) as usize;
    }
    // The draws include degenerate configurations.
    assert!(zero2 > 20 && zero3 > 0, "{zero2} {zero3}");
}

#[test]
fn line_meets_lie_on_both_lines() {
    let mut rng = SplitMix64(0x11e5);
    let (mut met, mut parallel) = (0, 0);
    for _ in 0..2000 {
        let v = ints(&mut rng, 8);
        let pt = |i: usize| Point2::new(p(v[i]), p(v[i + 1]));
        let (a, b, c, d) = (pt(0), pt(2), pt(4), pt(6));
        let crossing = b.sub(&a).cross(&d.sub(&c)).sign() != Sign::Zero;
        match Plain::line_meet(&a, &b, &c, &d) {
            Some(m) => {
                assert!(crossing, "{v:?}");
                assert_eq!(orient2d(&a, &b, &m), Sign::Zero, "{v:?}");
                assert_eq!(orient2d(&c, &d, &m), Sign::Zero, "{v:?}");
                met += 1;
            }
            None => {
                // parallel lines (or a degenerate one) have no single meet
                assert!(!crossing, "{v:?}");
                parallel += 1;
            }
        }
    }
    assert!(met > 100 && parallel > 0, "{met} {parallel}");
}
