//! Lines and conics of the plane with rational coefficients: their
//! x-monotone branches, values at rational and algebraic abscissas, their
//! meets, and the antiderivatives that give areas.
//!
//! A curve is `A x^2 + B x y + C y^2 + D x + E y + F = 0`. The regions code
//! works in a sheared chart where no curve is vertical: a line has `E != 0`
//! (A = B = C = 0), a conic has `C != 0`. Then a conic's branches are
//! `y = (-(B x + E) + s sqrt(disc(x))) / (2 C)` for `s = -1, +1`, with
//! `disc(x) = (B x + E)^2 - 4 C (A x^2 + D x + F)`, defined where `disc >= 0`;
//! the branch `s` is a continuous function there, and the two branches meet
//! only at the roots of `disc` (the vertical tangents).
//!
//! Areas: `integral sqrt(a x^2 + b x + c) dx` in closed form (e.g. Gradshteyn
//! and Ryzhik, Table of Integrals, 2.262.1 with 2.261), evaluated in
//! rational interval arithmetic (see [`Curve::antiderivative_precise`]).

use super::algebra::{quadratic_roots, Iv, Quad};
use super::algebraic::{real_roots, Poly, Real};
use super::precise::Ball;
use crate::kernel::Rational;
use num_bigint::BigInt;
use num_traits::{One, Signed, Zero};
use std::cmp::Ordering;

fn r(n: i64) -> Rational {
    Rational::from_integer(BigInt::from(n))
}

/// A meet of two conics: its abscissa and the pairs of branch signs
/// (first conic's, second's) that meet there.
pub type ConicMeet = (Real, Vec<(i8, i8)>);

/// A line or conic, `[A, B, C, D, E, F]` as in the module docs.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Curve {
    /// Coefficients of x^2, xy, y^2, x, y, 1.
    pub c: [Rational; 6],
}

/// One x-monotone branch: the curve and, for a conic, the sign of the
/// radical (0 for a line).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Branch {
    /// Index of the curve in its owner's list.
    pub curve: usize,
    /// -1, +1 for a conic, 0 for a line.
    pub sign: i8,
}

impl Curve {
    /// The line `a x + b y + c = 0`.
    pub fn line(a: Rational, b: Rational, c: Rational) -> Curve {
        let z = Rational::zero();
        Curve {
            c: [z.clone(), z.clone(), z, a, b, c],
        }
    }

    /// True when the quadratic part vanishes.
    pub fn is_line(&self) -> bool {
        self.c[0].is_zero() && self.c[1].is_zero() && self.c[2].is_zero()
    }

    /// True when every coefficient is zero.
    pub fn is_zero(&self) -> bool {
        self.c.iter().all(|v| v.is_zero())
    }

    /// True when the curve is empty for trivial reasons: a non-zero constant.
    pub fn is_constant(&self) -> bool {
        self.c[..5].iter().all(|v| v.is_zero())
    }

    /// The same curve scaled so that its first non-zero coefficient is 1
    /// (so equal curves compare equal).
    pub fn normalized(&self) -> Curve {
        let lead = self.c.iter().find(|v| !v.is_zero()).cloned();
        match lead {
            None => self.clone(),
            Some(l) => Curve {
                c: self.c.clone().map(|v| v / &l),
            },
        }
    }

    /// The value at a point.
    pub fn eval(&self, x: &Rational, y: &Rational) -> Rational {
        let c = &self.c;
        &c[0] * x * x + &c[1] * x * y + &c[2] * y * y + &c[3] * x + &c[4] * y + &c[5]
    }

    /// The curve in coordinates `x = x' + sx`, `y = y' + sy` (exact).
    pub fn shifted(&self, sx: &Rational, sy: &Rational) -> Curve {
        let [a, b, c, d, e, _f] = self.c.clone();
        let two = r(2);
        let nd = &d + &two * &a * sx + &b * sy;
        let ne = &e + &b * sx + &two * &c * sy;
        let nf = self.eval(sx, sy);
        Curve {
            c: [a, b, c, nd, ne, nf],
        }
    }

    /// The curve in the coordinates `(u, v)` with `x = u + k v`, `y = v`.
    pub fn sheared(&self, k: &Rational) -> Curve {
        let [a, b, c, d, e, f] = self.c.clone();
        let two = r(2);
        // x^2 = u^2 + 2k uv + k^2 v^2; xy = uv + k v^2; x = u + k v
        Curve {
            c: [
                a.clone(),
                &two * k * &a + &b,
                k * k * &a + k * &b + &c,
                d.clone(),
                k * &d + &e,
                f,
            ],
        }
    }

    /// `y` as a polynomial substituted: `g(x, m x + q)` as `[p0, p1, p2]`.
    fn on_line(&self, m: &Rational, q: &Rational) -> [Rational; 3] {
        let [a, b, c, d, e, f] = &self.c;
        // y = m x + q
        let p2 = a + b * m + c * m * m;
        let p1 = b * q + r(2) * c * m * q + d + e * m;
        let p0 = c * q * q + e * q + f;
        [p0, p1, p2]
    }

    /// A line's slope and intercept `y = m x + q` (a non-vertical line).
    pub fn slope_intercept(&self) -> (Rational, Rational) {
        debug_assert!(self.is_line() && !self.c[4].is_zero());
        let e = &self.c[4];
        (-&self.c[3] / e, -&self.c[5] / e)
    }

    /// The discriminant of a conic in y: `disc(x) = [p0, p1, p2]`.
    pub fn disc(&self) -> [Rational; 3] {
        let [a, b, c, d, e, f] = &self.c;
        let four = r(4);
        [
            e * e - &four * c * f,
            r(2) * b * e - &four * c * d,
            b * b - &four * c * a,
        ]
    }

    /// A conic (with `C != 0`) that is a pair of lines with rational
    /// coefficients, as those lines (one line for a double line); `None`
    /// otherwise. Solved in y, the conic is two lines exactly when its
    /// discriminant in y is the square of a rational affine function:
    /// `disc(x) = (s x + t)^2`, and then the lines are
    /// `2 C y + B x + E -+ (s x + t) = 0`.
    pub fn rational_lines(&self) -> Option<Vec<Curve>> {
        if self.is_line() || self.c[2].is_zero() {
            return None;
        }
        let [p0, p1, p2] = self.disc();
        let (s, t) = if p2.is_zero() {
            if !p1.is_zero() {
                return None;
            }
            (Rational::zero(), super::algebra::rational_sqrt(&p0)?)
        } else {
            let s = super::algebra::rational_sqrt(&p2)?;
            // p1 = 2 s t, p0 = t^2
            let t = &p1 / (r(2) * &s);
            if &t * &t != p0 {
                return None;
            }
            (s, t)
        };
        let [_, b, c, _, e, _] = &self.c;
        let two_c = r(2) * c;
        let l1 = Curve::line(b - &s, two_c.clone(), e - &t).normalized();
        let l2 = Curve::line(b + &s, two_c, e + &t).normalized();
        if l1 == l2 {
            Some(vec![l1])
        } else {
            Some(vec![l1, l2])
        }
    }

    /// The abscissas where a conic has a vertical tangent.
    pub fn vertical_tangents(&self) -> Vec<Quad> {
        if self.is_line() {
            return Vec::new();
        }
        let [p0, p1, p2] = self.disc();
        if p0.is_zero() && p1.is_zero() && p2.is_zero() {
            return Vec::new(); // a double line: no vertical tangent
        }
        quadratic_roots(&p2, &p1, &p0)
    }

    /// The abscissas where the curve meets the non-vertical line `other`.
    pub fn meets_line(&self, other: &Curve) -> Vec<Quad> {
        let (m, q) = other.slope_intercept();
        let [p0, p1, p2] = self.on_line(&m, &q);
        if p0.is_zero() && p1.is_zero() && p2.is_zero() {
            return Vec::new(); // the line is part of the curve
        }
        quadratic_roots(&p2, &p1, &p0)
    }

    /// The meets of two distinct conics (both with `C != 0`): per abscissa
    /// (a root of the resultant in y, a quartic), the pairs of branches
    /// (sign of `self`'s, sign of `other`'s) that meet there. `None` when
    /// the resultant vanishes identically (a common component).
    ///
    /// With `g = a2 y^2 + a1 y + a0` and `h = b2 y^2 + b1 y + b0` (`a2`,
    /// `b2` constants, `a1`, `b1` affine and `a0`, `b0` quadratic in x),
    /// `a2 h - b2 g = S1 y + S0` with `S1 = a2 b1 - b2 a1`,
    /// `S0 = a2 b0 - b2 a0`, and the resultant is
    /// `S0^2 - S1 (a1 b0 - b1 a0)`. At a root x where `S1 != 0` the one
    /// common point is `y = -S0 / S1` (real), on the branch of `g` of sign
    /// `sign(2 a2 y + a1) = sign(a1 S1 - 2 a2 S0) sign(S1)` (both branches
    /// when that is zero: a vertical tangent), and likewise for `h`. Where
    /// `S1 = 0` also `S0 = 0`: the two quadratics in y are proportional,
    /// so they share both roots, real when `disc(x) >= 0`; the branch of
    /// sign s of `g` is the one of sign `s sign(a2) sign(b2)` of `h`.
    pub fn meets_conic(&self, other: &Curve) -> Option<Vec<ConicMeet>> {
        let parts = |g: &Curve| {
            let [a, b, c, d, e, f] = g.c.clone();
            (
                Poly::constant(c),
                Poly::new(vec![e, b]),
                Poly::new(vec![f, d, a]),
            )
        };
        let (a2, a1, a0) = parts(self);
        let (b2, b1, b0) = parts(other);
        let s1 = a2.mul(&b1).sub(&b2.mul(&a1));
        let s0 = a2.mul(&b0).sub(&b2.mul(&a0));
        let w = a1.mul(&b0).sub(&b1.mul(&a0));
        let res = s0.mul(&s0).sub(&s1.mul(&w));
        if res.is_zero() {
            return None;
        }
        let two = Poly::constant(r(2));
        let tg = a1.mul(&s1).sub(&two.mul(&a2).mul(&s0));
        let th = b1.mul(&s1).sub(&two.mul(&b2).mul(&s0));
        let disc = Poly::new(self.disc().to_vec());
        let sign_c = |g: &Curve| if g.c[2].is_positive() { 1i8 } else { -1 };
        let flip = sign_c(self) * sign_c(other);
        let signs = |s: i32| -> Vec<i8> {
            match s {
                0 => vec![-1, 1],
                s => vec![s as i8],
            }
        };
        let mut out = Vec::new();
        for x in real_roots(&res) {
            let ss1 = x.sign_of(&s1);
            let pairs: Vec<(i8, i8)> = if ss1 != 0 {
                let gs = signs(x.sign_of(&tg) * ss1);
                let hs = signs(x.sign_of(&th) * ss1);
                gs.iter()
                    .flat_map(|&a| hs.iter().map(move |&b| (a, b)))
                    .collect()
            } else {
                match x.sign_of(&disc) {
                    -1 => continue, // complex common points only
                    0 => vec![(-1, -1), (-1, 1), (1, -1), (1, 1)],
                    _ => vec![(-1, -flip), (1, flip)],
                }
            };
            out.push((x, pairs));
        }
        Some(out)
    }

    /// The branches' values at a rational abscissa, increasing: (branch
    /// sign, value).
    pub fn values_at(&self, x: &Rational) -> Vec<(i8, Quad)> {
        if self.is_line() {
            let (m, q) = self.slope_intercept();
            return vec![(0, Quad::rational(m * x + q))];
        }
        let [a, b, c, d, e, f] = &self.c;
        let bx = b * x + e;
        let cx = a * x * x + d * x + f;
        let disc = &bx * &bx - r(4) * c * &cx;
        if disc.is_negative() {
            return Vec::new();
        }
        let two_c = r(2) * c;
        let mid = -&bx / &two_c;
        let k = Rational::one() / &two_c;
        let mut out = vec![
            (-1, Quad::new(mid.clone(), -k.clone(), disc.clone())),
            (1, Quad::new(mid, k, disc)),
        ];
        if out[0].1.cmp_exact(&out[1].1) == Ordering::Greater {
            out.swap(0, 1);
        }
        out
    }

    /// The value of one branch at a rational abscissa (if defined).
    pub fn branch_at(&self, sign: i8, x: &Rational) -> Option<Quad> {
        self.values_at(x)
            .into_iter()
            .find(|(s, _)| *s == sign)
            .map(|(_, v)| v)
    }

    /// An enclosure of a branch's value at `x` (an interval of abscissas).
    pub fn branch_interval(&self, sign: i8, x: Iv) -> Iv {
        let iv = |q: &Rational| Iv::of(q);
        if self.is_line() {
            let (m, q) = self.slope_intercept();
            return iv(&m).times(x).plus(iv(&q));
        }
        let [a, b, c, d, e, f] = &self.c;
        let bx = iv(b).times(x).plus(iv(e));
        let cx = iv(a).times(x).times(x).plus(iv(d).times(x)).plus(iv(f));
        let disc = bx.times(bx).minus(Iv::point(4.0).times(iv(c)).times(cx));
        let root = disc.sqrt();
        let signed = if sign < 0 { root.negated() } else { root };
        bx.negated().plus(signed).over(Iv::point(2.0).times(iv(c)))
    }
}

impl Curve {
    /// The antiderivative `G(x)` of a branch `y(x)`: `m x^2 / 2 + q x` for a
    /// line; for a conic `(-(B x^2 / 2 + E x) + s F(x)) / (2 C)` with
    /// `F' = sqrt(disc)` (`precise::sqrt_quadratic_integral`). Enclosed for
    /// `x` in the ball with rational arithmetic at about `p` bits: no
    /// binary64 function is involved. `None` when the precision does not
    /// suffice to choose a branch of the closed form.
    pub fn antiderivative_precise(&self, sign: i8, x: &Ball, p: u32) -> Option<Ball> {
        let x2 = x.mul(x, p);
        if self.is_line() {
            let (m, q) = self.slope_intercept();
            return Some(x2.scale(&(m / r(2)), p).add(&x.scale(&q, p), p));
        }
        let [_, b, c, _, e, _] = &self.c;
        let [p0, p1, p2] = self.disc();
        let f = super::precise::sqrt_quadratic_integral(&p2, &p1, &p0, x, p)?;
        let t1 = x2.scale(&(b / r(2)), p).add(&x.scale(e, p), p).neg();
        let f = if sign < 0 { f.neg() } else { f };
        Some(t1.add(&f, p).scale(&(Rational::one() / (r(2) * c)), p))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(n: i64, d: i64) -> Rational {
        Rational::new(BigInt::from(n), BigInt::from(d))
    }

    /// A binary64 transcription of the closed form of
    /// `precise::sqrt_quadratic_integral` (value and the sum of the
    /// magnitudes of its terms), checked here by differentiating back.
    fn sqrt_quadratic_integral(a: f64, b: f64, c: f64, x: f64) -> (f64, f64) {
        let disc = (a * x * x + b * x + c).max(0.0);
        let s = disc.sqrt();
        if a == 0.0 {
            if b == 0.0 {
                return (c.max(0.0).sqrt() * x, (c.max(0.0).sqrt() * x).abs());
            }
            let v = 2.0 / (3.0 * b) * disc * s;
            return (v, v.abs());
        }
        let u = 2.0 * a * x + b;
        let t1 = u * s / (4.0 * a);
        let k = (4.0 * a * c - b * b) / (8.0 * a);
        if k == 0.0 {
            return (t1, t1.abs());
        }
        let integral_inv = if a > 0.0 {
            // (1 / sqrt a) ln |2 sqrt(a) s + u|, written without cancellation
            let sa = a.sqrt();
            let l = if u >= 0.0 {
                (2.0 * sa * s + u).ln()
            } else {
                (4.0 * a * c - b * b).abs().ln() - (2.0 * sa * s - u).ln()
            };
            l / sa
        } else {
            let sa = (-a).sqrt();
            let root = (b * b - 4.0 * a * c).max(0.0).sqrt();
            let arg = if root > 0.0 {
                (u / root).clamp(-1.0, 1.0)
            } else {
                0.0
            };
            -arg.asin() / sa
        };
        let t2 = k * integral_inv;
        (t1 + t2, t1.abs() + t2.abs())
    }

    /// F' = sqrt(disc): checked against central differences for the three
    /// kinds (a > 0, a < 0, a = 0).
    #[test]
    fn sqrt_integral_differentiates_back() {
        for &(a, b, c, x) in &[
            (1.0, 0.5, 2.0, 0.3),
            (1.0, -3.0, 2.5, -0.2),
            (-1.0, 0.2, 1.0, 0.1),
            (-2.0, 1.0, 3.0, -0.7),
            (0.0, 2.0, 1.0, 0.4),
            (0.0, 0.0, 4.0, 0.4),
        ] {
            let h = 1e-5;
            let d = (sqrt_quadratic_integral(a, b, c, x + h).0
                - sqrt_quadratic_integral(a, b, c, x - h).0)
                / (2.0 * h);
            let exact = (a * x * x + b * x + c).sqrt();
            assert!((d - exact).abs() < 1e-8, "{a} {b} {c} {x}: {d} vs {exact}");
        }
    }

    /// The unit circle x^2 + y^2 = 1: the upper branch's integral from -1
    /// to 1 is pi / 2; the branch values at x = 3/5 are -4/5 and 4/5.
    #[test]
    fn circle_branches_and_area() {
        let circle = Curve {
            c: [q(1, 1), q(0, 1), q(1, 1), q(0, 1), q(0, 1), q(-1, 1)],
        };
        let v = circle.values_at(&q(3, 5));
        assert_eq!(v.len(), 2);
        assert_eq!(v[0].1, Quad::rational(q(-4, 5)));
        assert_eq!(v[1].1, Quad::rational(q(4, 5)));
        let p = 80;
        let g = |x: i64| {
            circle
                .antiderivative_precise(1, &Ball::point(q(x, 1)), p)
                .expect("defined")
        };
        let area = g(1).sub(&g(-1), p);
        let f = crate::io::number::nearest_f64;
        let half = std::f64::consts::FRAC_PI_2; // within half an ulp of pi / 2
        assert!(f(&area.lo) <= half * (1.0 + 2e-16) && half * (1.0 - 2e-16) <= f(&area.hi));
        assert!(f(&area.width()) < 1e-20, "{area:?}");
        let vt = circle.vertical_tangents();
        assert_eq!(vt, vec![Quad::rational(q(-1, 1)), Quad::rational(q(1, 1))]);
        // the line y = x / 2 meets it at x = +-2/sqrt5
        let line = Curve::line(q(1, 2), q(-1, 1), q(0, 1));
        let m = circle.meets_line(&line);
        assert_eq!(m.len(), 2);
        let iv = m[1].interval();
        assert!(iv.lo <= 0.894428 && iv.hi >= 0.894427);
    }

    /// The circle x^2 + y^2 = 4 and the hyperbola y^2 + x y = 2, by hand:
    /// S1 = x, S0 = 2 - x^2, the resultant 2 (x^4 - 4 x^2 + 2) (Eisenstein
    /// at 2: irreducible, so the abscissas are degree-four numbers
    /// +-sqrt(2 +- sqrt 2) = +-1.847759, +-0.765367), the common point
    /// y = (x^2 - 2) / x, and the branch signs sign(2y) for the circle and
    /// sign(2y + x) for the hyperbola: (-1.85, y = -0.77): (-, -);
    /// (-0.77, 1.85): (+, +); (0.77, -1.85): (-, -); (1.85, 0.77): (+, +).
    /// Two circles of radius 1 centred 1 apart: S1 = 0, the meets at
    /// x = 1/2 on both branches pairwise (the proportional case).
    #[test]
    fn conic_conic_meets() {
        let circle = Curve {
            c: [q(1, 1), q(0, 1), q(1, 1), q(0, 1), q(0, 1), q(-4, 1)],
        };
        let hyp = Curve {
            c: [q(0, 1), q(1, 1), q(1, 1), q(0, 1), q(0, 1), q(-2, 1)],
        };
        let m = circle.meets_conic(&hyp).expect("no common component");
        let want = [
            (-1.8477590650225735, (-1, -1)),
            (-0.7653668647301796, (1, 1)),
            (0.7653668647301796, (-1, -1)),
            (1.8477590650225735, (1, 1)),
        ];
        assert_eq!(m.len(), 4);
        for ((x, pairs), (w, p)) in m.iter().zip(want) {
            let iv = x.interval();
            assert!(iv.lo <= w && w <= iv.hi, "{iv:?} vs {w}");
            assert!(x.as_quad().is_none(), "degree four");
            assert_eq!(pairs, &vec![p]);
        }
        // the other way round: the same abscissas, pairs swapped
        let m2 = hyp.meets_conic(&circle).expect("meets");
        assert_eq!(m2[1].1, vec![(1, 1)]);
        let c1 = Curve {
            c: [q(1, 1), q(0, 1), q(1, 1), q(0, 1), q(0, 1), q(-1, 1)],
        };
        let c2 = Curve {
            c: [q(1, 1), q(0, 1), q(1, 1), q(-2, 1), q(0, 1), q(0, 1)],
        };
        let m = c1.meets_conic(&c2).expect("meets");
        assert_eq!(m.len(), 1);
        assert_eq!(m[0].0.as_rational(), Some(&q(1, 2)));
        assert_eq!(m[0].1, vec![(-1, -1), (1, 1)]);
        // a circle far from the first: no real meet (S1 = 0, disc < 0 at
        // the resultant's root x = 5/2... and none elsewhere)
        let c3 = Curve {
            c: [q(1, 1), q(0, 1), q(1, 1), q(-10, 1), q(0, 1), q(24, 1)],
        };
        assert!(c1.meets_conic(&c3).expect("meets").is_empty());
    }

    /// (x + y - 1)(2x - y + 3) = 2x^2 + xy - y^2 + x + 4y - 3 splits back
    /// into its two lines; the unit circle does not split.
    #[test]
    fn line_pairs_split() {
        let g = Curve {
            c: [q(2, 1), q(1, 1), q(-1, 1), q(1, 1), q(4, 1), q(-3, 1)],
        };
        let mut lines = g.rational_lines().expect("a line pair");
        lines.sort_by_key(|l| format!("{:?}", l.c));
        let mut want = vec![
            Curve::line(q(1, 1), q(1, 1), q(-1, 1)).normalized(),
            Curve::line(q(2, 1), q(-1, 1), q(3, 1)).normalized(),
        ];
        want.sort_by_key(|l| format!("{:?}", l.c));
        assert_eq!(lines, want);
        let circle = Curve {
            c: [q(1, 1), q(0, 1), q(1, 1), q(0, 1), q(0, 1), q(-1, 1)],
        };
        assert!(circle.rational_lines().is_none());
    }

    /// Shifting and shearing are exact substitutions: the shifted curve at
    /// (x - sx, y - sy) has the value of the curve at (x, y).
    #[test]
    fn shift_and_shear_substitute() {
        let g = Curve {
            c: [q(1, 2), q(-3, 1), q(2, 1), q(5, 1), q(-1, 3), q(7, 1)],
        };
        let (x, y) = (q(3, 7), q(-5, 2));
        let (sx, sy) = (q(1, 3), q(2, 1));
        assert_eq!(
            g.shifted(&sx, &sy).eval(&(&x - &sx), &(&y - &sy)),
            g.eval(&x, &y)
        );
        let k = q(2, 5);
        // x = u + k v, y = v  => u = x - k y
        let u = &x - &k * &y;
        assert_eq!(g.sheared(&k).eval(&u, &y), g.eval(&x, &y));
    }
}
