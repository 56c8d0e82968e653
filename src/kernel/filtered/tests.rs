//! Tests of the filtered kernel: its intervals, its exact fallbacks and
//! its agreement with the exact kernel.

use super::super::interval::*;
use super::*;
use num_bigint::BigInt;

fn r(n: i64, d: i64) -> Rational {
    Rational::new(n.into(), d.into())
}

fn f(n: i64, d: i64) -> Filtered {
    Filtered::from_rational(&r(n, d))
}

fn fp3(x: f64, y: f64, z: f64) -> Point3<Filtered> {
    Point3::new(Filtered::point(x), Filtered::point(y), Filtered::point(z))
}

fn rp3(p: &Point3<Filtered>) -> Point3<Rational> {
    Point3::new(
        p.x.to_rational().unwrap(),
        p.y.to_rational().unwrap(),
        p.z.to_rational().unwrap(),
    )
}

#[test]
fn constructions_equal_the_exact_formulas() {
    // Central projections and line meets built as shared constructions
    // have the exact values of the plain formulas in rationals.
    let plane = Plane::through(
        &fp3(0.0, 0.0, 0.1),
        &fp3(1.0, 0.3, 0.0),
        &fp3(0.2, 1.0, 0.05),
    );
    let rplane = Plane {
        normal: rp3(&plane.normal),
        offset: plane.offset.to_rational().unwrap(),
    };
    let q = fp3(0.37, 0.21, 3.3);
    let mut built = 0;
    for k in 0..50 {
        let x = fp3(0.1 * k as f64, 0.7 - 0.03 * k as f64, 1.0 + 0.01 * k as f64);
        let got = constructions::central_projection(&plane, &q, &x).unwrap();
        built += usize::from(!got.x.is_evaluated());
        let want = constructions::projection_formula(&rplane, &rp3(&q), &rp3(&x)).unwrap();
        assert_eq!(rp3(&got), want, "k = {k}");
    }
    assert!(built > 40, "{built}: most are lazy constructions");
    let p2 = |x: f64, y: f64| Point2::new(Filtered::point(x), Filtered::point(y));
    let r2 =
        |p: &Point2<Filtered>| Point2::new(p.x.to_rational().unwrap(), p.y.to_rational().unwrap());
    for k in 1..50 {
        let t = k as f64 / 7.0;
        let (a, b, c, d) = (p2(0.1, t), p2(1.3, 0.2), p2(t, -1.0), p2(0.5, 2.0 + t));
        let got = constructions::line_meet_formula(&a, &b, &c, &d).map(|p| r2(&p));
        let fused = Filtered::line_meet(&a, &b, &c, &d).map(|p| r2(&p));
        let want = constructions::line_meet_formula(&r2(&a), &r2(&b), &r2(&c), &r2(&d));
        assert_eq!(fused, want);
        assert_eq!(got, want);
    }
    // parallel lines: no meet, decided on the intervals or exactly
    let (a, b) = (p2(0.0, 0.0), p2(1.0, 0.375));
    let (c, d) = (p2(0.0, 1.0), p2(2.0, 1.75));
    assert!(Filtered::line_meet(&a, &b, &c, &d).is_none());
    let (c, d) = (p2(0.0, 1.0), p2(1.0, 1.1)); // 1.1 - 1 is not 0.1 in binary64
    assert!(Filtered::line_meet(&a, &p2(1.0, 0.1), &c, &d).is_some());
    // a denominator too close to zero for the intervals: the fallback
    let eps = Filtered::from_rational(&r(1, 1 << 62).pow(3));
    let b2 = Point2::new(Filtered::one(), Filtered::point(0.1) + eps);
    let m = Filtered::line_meet(&a, &b2, &c, &d).map(|p| r2(&p));
    let want = constructions::line_meet_formula(&r2(&a), &r2(&b2), &r2(&c), &r2(&d));
    assert_eq!(m, want);
    assert!(m.is_some());
}

#[test]
fn projected_ties_are_decided_by_construction() {
    // Box vertices that differ in y only have images with the same x:
    // the tie is seen without evaluating either coordinate exactly.
    let floor = Plane::with_normal(fp3(0.0, 0.0, 1.0), &fp3(0.0, 0.0, 0.0));
    let q = fp3(0.3, 0.1, 2.0);
    let a = fp3(0.7, 0.2, 1.1);
    let b = fp3(0.7, 0.9, 1.1);
    let pa = constructions::central_projection(&floor, &q, &a).unwrap();
    let pb = constructions::central_projection(&floor, &q, &b).unwrap();
    assert!(!pa.x.is_evaluated() && !pb.x.is_evaluated());
    assert_eq!(pa.x.cmp_to(&pb.x), Ordering::Equal);
    assert!(pa.x == pb.x);
    assert!(!pa.x.is_evaluated() && !pb.x.is_evaluated());
    assert_eq!(pa.x.to_rational(), pb.x.to_rational());
    // a different height: not a tie, and not claimed to be one
    let c = fp3(0.7, 0.9, 1.3);
    let pc = constructions::central_projection(&floor, &q, &c).unwrap();
    assert_ne!(pa.x.cmp_to(&pc.x), Ordering::Equal);
    assert_ne!(pa.x.to_rational(), pc.x.to_rational());
}

#[test]
#[should_panic(expected = "internal error")]
fn a_recomputed_value_outside_its_enclosure_is_an_internal_error() {
    let later = Arc::new(Deferred::new(|| vec![Filtered::from_rational(&r(1, 3))]));
    let v = Filtered::from_probe(&Probe::from_rational(&r(2, 3)), &later, 0);
    let _ = v.to_rational();
}

#[test]
fn a_recomputed_value_inside_its_enclosure_is_the_exact_value() {
    let later = Arc::new(Deferred::new(|| vec![Filtered::from_rational(&r(1, 3))]));
    let v = Filtered::from_probe(&Probe::from_rational(&r(1, 3)), &later, 0);
    assert_eq!(v.to_rational(), Some(r(1, 3)));
}

#[test]
fn static_filters_agree_with_exact_orientation() {
    use crate::kernel::{orient2d, orient3d};
    let mut rng = crate::rng::SplitMix64(0x2545f4914f6cdd1d);
    let mut unit = || rng.next_f64() - 0.5;
    let q = |v: f64| Rational::from_float(v).unwrap();
    let (mut decided2, mut decided3) = (0, 0);
    let (mut decided_tiny, mut decided_huge) = (0, 0);
    for round in 0..7000 {
        // binary64 scales, the last four outside the adaptive
        // predicates' safe range (no underflow yet; products
        // underflowing to subnormals or zero; near overflow), where
        // only orient3d_static and the kernels are asked
        let scales = [
            1e-30,
            1e6,
            1.0,
            2f64.powi(-200),
            2f64.powi(-345),
            2f64.powi(-520),
            2f64.powi(340),
        ];
        let scale = scales[(round / 3) % 7];
        let extreme = (round / 3) % 7 >= 3;
        let mut p: Vec<[f64; 3]> = (0..4)
            .map(|_| [unit() * scale, unit() * scale, unit() * scale])
            .collect();
        if round % 3 == 0 {
            // Nearly degenerate: c (and d) on the line (plane) through
            // the others, rounded.
            let t = unit();
            let (p0, p1) = (p[0], p[1]);
            let p2: [f64; 3] = std::array::from_fn(|k| p0[k] + t * (p1[k] - p0[k]));
            let p3: [f64; 3] = std::array::from_fn(|k| p2[k] + 0.5 * (p2[k] - p0[k]));
            p[2] = p2;
            p[3] = p3;
        } else if round % 3 == 1 {
            // Nearly coplanar: d on the plane through a, b, c, rounded.
            // (Below the safe range, a static bound without an
            // underflow term gets many of these wrong.)
            let (s, t) = (unit(), unit());
            let (p0, p1, p2) = (p[0], p[1], p[2]);
            p[3] = std::array::from_fn(|k| p0[k] + s * (p1[k] - p0[k]) + t * (p2[k] - p0[k]));
        }
        let e2 = |v: [f64; 3]| Point2::new(q(v[0]), q(v[1]));
        let exact2 = orient2d(&e2(p[0]), &e2(p[1]), &e2(p[2]));
        let static2 = orient2d_static([p[0][0], p[0][1]], [p[1][0], p[1][1]], [p[2][0], p[2][1]]);
        if let (Some(s), false) = (static2, extreme) {
            decided2 += 1;
            assert_eq!(s, exact2, "{p:?}");
        }
        let e3 = |v: [f64; 3]| Point3::new(q(v[0]), q(v[1]), q(v[2]));
        let exact3 = orient3d(&e3(p[0]), &e3(p[1]), &e3(p[2]), &e3(p[3]));
        if let Some(s) = orient3d_static(p[0], p[1], p[2], p[3]) {
            decided3 += 1;
            match (round / 3) % 7 {
                3 => decided_tiny += 1,
                6 => decided_huge += 1,
                _ => {}
            }
            assert_eq!(s, exact3, "{p:?}");
        }
        // and the probe's orientation, certified or not
        let pr = |x: f64| Probe::new(x, x);
        let p3 = |v: [f64; 3]| Point3::new(pr(v[0]), pr(v[1]), pr(v[2]));
        let (s, sure) = crate::kernel::certified(|| {
            Probe::orient3d(&p3(p[0]), &p3(p[1]), &p3(p[2]), &p3(p[3]))
        });
        if sure {
            assert_eq!(s, exact3, "probe {p:?}");
        }
        // And the filtered kernel as a whole.
        let f2 = |v: [f64; 3]| {
            Point2::new(
                Filtered::from_rational(&q(v[0])),
                Filtered::from_rational(&q(v[1])),
            )
        };
        assert_eq!(orient2d(&f2(p[0]), &f2(p[1]), &f2(p[2])), exact2);
        let f3 = |v: [f64; 3]| {
            Point3::new(
                Filtered::from_rational(&q(v[0])),
                Filtered::from_rational(&q(v[1])),
                Filtered::from_rational(&q(v[2])),
            )
        };
        assert_eq!(orient3d(&f3(p[0]), &f3(p[1]), &f3(p[2]), &f3(p[3])), exact3);
    }
    assert!(decided2 > 1000 && decided3 > 1200, "{decided2} {decided3}");
    // the static filter decides beyond the safe range too
    assert!(
        decided_tiny > 300 && decided_huge > 300,
        "{decided_tiny} {decided_huge}"
    );
}

#[test]
fn deep_chains_evaluate_and_drop_without_recursion() {
    // 60 000 dependent additions (below MAX_DEPTH), far deeper than any
    // recursion a 256 KiB stack allows, evaluated and dropped on such a
    // thread.
    let handle = std::thread::Builder::new()
        .stack_size(256 * 1024)
        .spawn(|| {
            let third = Filtered::from_rational(&r(1, 3));
            let seventh = Filtered::from_rational(&r(1, 7));
            let mut x = third.clone();
            for _ in 0..60_000 {
                x = x + seventh.clone();
            }
            let depth = x.depth();
            let exact = x.to_rational();
            drop(x);
            (depth, exact)
        })
        .expect("spawn");
    let (depth, exact) = handle.join().expect("no stack overflow");
    assert_eq!(depth, 60_000);
    assert_eq!(exact, Some(r(1, 3) + r(60_000, 7)));
}

#[test]
fn outward_steps_pass_the_neighbours() {
    let mut rng = crate::rng::SplitMix64(0x1234_5678_9abc_def1);
    for _ in 0..100_000 {
        let x = f64::from_bits(rng.next_u64());
        if !x.is_finite() {
            continue;
        }
        let (u, d) = (up(x), down(x));
        assert!(u >= next_up(x), "{x:e}: up {u:e}");
        assert!(d <= next_down(x), "{x:e}: down {d:e}");
    }
    for x in [
        0.0,
        -0.0,
        f64::from_bits(1),
        -f64::MIN_POSITIVE,
        1.0,
        -1.0,
        2.0,
        -2.0,
    ] {
        assert!(up(x) >= next_up(x) && down(x) <= next_down(x), "{x:e}");
    }
    assert_eq!(up(f64::MAX), f64::INFINITY);
}

#[test]
fn next_up_and_down() {
    assert_eq!(next_up(1.0), 1.0 + f64::EPSILON);
    assert_eq!(next_down(1.0), 1.0 - f64::EPSILON / 2.0);
    assert_eq!(next_up(0.0), 5e-324);
    assert_eq!(next_up(-0.0), 5e-324);
    assert_eq!(next_down(0.0), -5e-324);
    assert_eq!(next_up(-5e-324), 0.0);
    assert_eq!(next_up(f64::MAX), f64::INFINITY);
    assert_eq!(next_down(f64::INFINITY), f64::MAX);
    assert_eq!(next_up(f64::NEG_INFINITY), -f64::MAX);
    assert_eq!(next_up(f64::INFINITY), f64::INFINITY);
    assert!(next_up(f64::NAN).is_nan());
    assert_eq!(next_up(-1.0), -1.0 + f64::EPSILON / 2.0);
    assert_eq!(next_down(f64::MIN_POSITIVE), f64::MIN_POSITIVE - 5e-324);
}

fn contains(iv: Interval, q: &Rational) -> bool {
    let lo = Rational::from_float(iv.lo);
    let hi = Rational::from_float(iv.hi);
    lo.is_none_or(|l| &l <= q) && hi.is_none_or(|h| q <= &h)
}

#[test]
fn interval_operations_enclose_exact_results() {
    let mut rng = crate::rng::SplitMix64(0x2545_f491_4f6c_dd1d);
    let mut points = 0;
    for i in 0..20_000 {
        // mostly moderate values, some extreme and subnormal ones
        let pick = |bits: u64, k: u64| -> f64 {
            match k % 4 {
                0 => (bits % 2001) as f64 - 1000.0,
                1 => f64::from_bits(bits),
                _ => {
                    let e = (bits >> 52) % 120;
                    f64::from_bits((bits & 0x800f_ffff_ffff_ffff) | ((e + 963) << 52))
                }
            }
        };
        let (x, y) = (
            pick(rng.next_u64(), rng.next_u64()),
            pick(rng.next_u64(), rng.next_u64()),
        );
        if !x.is_finite() || !y.is_finite() {
            continue;
        }
        let (qx, qy) = (
            Rational::from_float(x).unwrap(),
            Rational::from_float(y).unwrap(),
        );
        let (ix, iy) = (Interval::point(x), Interval::point(y));
        let cases = [
            (ix.add(iy), &qx + &qy),
            (ix.sub(iy), &qx - &qy),
            (ix.mul(iy), &qx * &qy),
        ];
        for (iv, q) in cases {
            assert!(iv.lo <= iv.hi);
            assert!(contains(iv, &q), "{x:e} {y:e} {iv:?}");
            if iv.is_point() {
                points += 1;
                assert_eq!(Rational::from_float(iv.lo).unwrap(), q);
            }
        }
        if y != 0.0 {
            let iv = ix.div(iy);
            assert!(contains(iv, &(&qx / &qy)), "{x:e} / {y:e} {iv:?}");
        }
        // wide intervals
        if i % 5 == 0 {
            let wx = Interval::new(x.min(y), x.max(y));
            let z = pick(rng.next_u64(), 0);
            let qz = Rational::from_float(z).unwrap();
            let mid = (&qx + &qy) / r(2, 1);
            let wz = Interval::point(z);
            assert!(contains(wx.mul(wz), &(&mid * &qz)));
            assert!(contains(wx.add(wz), &(&mid + &qz)));
            if z != 0.0 {
                assert!(contains(wx.div(wz), &(&mid / &qz)));
            }
            // wide times wide, every sign pattern: the four corner
            // products (hence the whole range) are enclosed
            let (u, w) = (
                pick(rng.next_u64(), rng.next_u64()),
                pick(rng.next_u64(), rng.next_u64()),
            );
            if u.is_finite() && w.is_finite() {
                let wy = Interval::new(u.min(w), u.max(w));
                let prod = wx.mul(wy);
                for cx in [wx.lo, wx.hi] {
                    for cy in [wy.lo, wy.hi] {
                        let c =
                            Rational::from_float(cx).unwrap() * Rational::from_float(cy).unwrap();
                        assert!(contains(prod, &c), "{wx:?} * {wy:?} = {prod:?}");
                    }
                }
            }
            if !(wx.lo <= 0.0 && wx.hi >= 0.0) {
                assert!(contains(wz.div(wx), &(&qz / &mid)));
            } else {
                assert_eq!(wz.div(wx), Interval::ENTIRE);
            }
        }
    }
    assert!(points > 1000, "{points}");
    // overflow and NaN widen to the whole line
    let big = Interval::point(f64::MAX);
    assert_eq!(big.add(big), Interval::ENTIRE);
    assert_eq!(big.mul(big), Interval::ENTIRE);
    assert_eq!(Interval::ENTIRE.mul(Interval::point(0.0)), Interval::ENTIRE);
    assert_eq!(
        Interval::point(1.0).div(Interval::point(0.0)),
        Interval::ENTIRE
    );
}

#[test]
fn leaf_intervals() {
    let third = f(1, 3);
    let (lo, hi) = third.interval();
    assert!(lo < 1.0 / 3.0 && 1.0 / 3.0 < hi);
    assert!(contains(third.interval, &r(1, 3)));
    assert_eq!(f(3, 8).interval(), (0.375, 0.375));
    let huge = Filtered::from_rational(&Rational::from_integer(BigInt::from(1) << 2000u32));
    assert_eq!(huge.interval, Interval::ENTIRE);
    assert_eq!(huge.sign(), Sign::Positive);
    let small = Filtered::from_rational(&Rational::new(1.into(), BigInt::from(1) << 2000u32));
    assert_eq!(small.interval(), (-5e-324, 5e-324));
    assert_eq!(small.sign(), Sign::Positive);
    assert_eq!((-small).sign(), Sign::Negative);
}

#[test]
fn ambiguous_intervals_decided_exactly() {
    let zero = f(1, 3) * f(3, 1) - f(1, 1);
    assert!(!zero.is_evaluated());
    assert!(zero.interval().0 < 0.0 && zero.interval().1 > 0.0);
    assert_eq!(zero.sign(), Sign::Zero);
    let tenths = f(1, 10) + f(2, 10) - f(3, 10);
    assert_eq!(tenths.sign(), Sign::Zero);
    assert_eq!(tenths.to_f64(), 0.0);
    assert_ne!(0.1 + 0.2 - 0.3, 0.0);
    assert_eq!(f(1, 10) + f(2, 10), f(3, 10));
    assert_eq!((f(1, 10) + f(2, 10)).cmp_to(&f(3, 10)), Ordering::Equal);
    assert_eq!((f(1, 10) + f(2, 10)).cmp_to(&f(1, 5)), Ordering::Greater);
    // a tiny positive difference
    let eps = Filtered::from_rational(&Rational::new(1.into(), BigInt::from(1) << 300u32));
    let d = (f(1, 3) + eps.clone()) * f(3, 1) - f(1, 1);
    assert_eq!(d.sign(), Sign::Positive);
    assert_eq!(d.to_rational(), Some(r(3, 1) * eps.to_rational().unwrap()));
}

#[test]
fn exact_operations_on_points_stay_points() {
    let x = f(3, 1) * f(5, 8) - f(15, 8);
    assert_eq!(x.interval(), (0.0, 0.0));
    assert_eq!(x.depth(), 0);
    assert_eq!(x.sign(), Sign::Zero);
    let y = f(1, 1) / f(4, 1);
    assert_eq!(y.interval(), (0.25, 0.25));
    assert_eq!(Filtered::zero() - Filtered::zero(), Filtered::zero());
    assert_eq!(
        (-Filtered::zero()).to_f64().to_bits(),
        0.0f64.to_bits(),
        "no negative zero"
    );
}

#[test]
fn depth_is_bounded_and_long_sums_are_exact() {
    let mut s = Filtered::zero();
    let mut exact = r(0, 1);
    for k in 1..=5000i64 {
        let t = f(k % 11 - 5, 3 + k % 4);
        s = s + t.clone() * t;
        exact += r((k % 11 - 5) * (k % 11 - 5), (3 + k % 4) * (3 + k % 4));
        assert!(s.depth() <= MAX_DEPTH);
    }
    assert_eq!(s.to_rational(), Some(exact.clone()));
    let diff = s - Filtered::from_rational(&exact);
    assert_eq!(diff.sign(), Sign::Zero);
    // a long product chain, then its sign
    let mut p = Filtered::one();
    for k in 1..200i64 {
        p = p * f(k + 1, k);
        assert!(p.depth() <= MAX_DEPTH);
    }
    assert_eq!(p.to_rational(), Some(r(200, 1)));
}

#[test]
fn thread_safety() {
    fn assert_send_sync<T: Send + Sync + Clone + fmt::Debug>() {}
    assert_send_sync::<Filtered>();
    let x = f(1, 3) * f(3, 1) - f(1, 1);
    let handles: Vec<_> = (0..4)
        .map(|_| {
            let x = x.clone();
            std::thread::spawn(move || x.to_rational())
        })
        .collect();
    for h in handles {
        assert_eq!(h.join().unwrap(), Some(r(0, 1)));
    }
    assert!(format!("{x:?}").contains("exact: 0"));
}

#[test]
fn robust_safe_matches_the_exact_kernel() {
    let mut values = vec![0.0, 1.0, -1.0, 0.1, 3.0e10, 5e-324, f64::MAX];
    for e in [-151, -150, -149, 148, 149, 150] {
        let p = 2f64.powi(e);
        values.extend([p, -p, next_down(p), next_up(p), 1.5 * p]);
    }
    for v in values {
        let q = Rational::from_float(v).unwrap();
        assert_eq!(
            robust_safe(v),
            super::super::exact::robust_safe_f64(&q).is_some(),
            "{v:e}"
        );
    }
}

fn p3(x: Filtered, y: Filtered, z: Filtered) -> Point3<Filtered> {
    Point3::new(x, y, z)
}

#[test]
fn orient3d_paths_agree_with_the_exact_kernel() {
    let mut rng = crate::rng::SplitMix64(0x9e37_79b9_7f4a_7c15);
    let mut next = || rng.within(1000);
    for round in 0..600 {
        // integers (robust path when degenerate), tenths (exact path) and
        // constructed values
        let den = [1, 10, 3][round % 3];
        let mut c = || f(next(), den);
        let (a, b, cc) = (p3(c(), c(), c()), p3(c(), c(), c()), p3(c(), c(), c()));
        let d = match round % 4 {
            // coplanar: a + (b - a) * s + (c - a) * t
            0 | 1 => {
                let (s, t) = (f(next(), 7), f(next(), 13));
                a.add(&b.sub(&a).scale(&s)).add(&cc.sub(&a).scale(&t))
            }
            2 => b
                .add(&cc)
                .sub(&a)
                .add(&p3(f(0, 1), f(0, 1), f(next() % 2, 1000))),
            _ => p3(c(), c(), c()),
        };
        let got = Filtered::orient3d(&a, &b, &cc, &d);
        let (ea, eb, ec, ed) = (rp3(&a), rp3(&b), rp3(&cc), rp3(&d));
        let want = super::super::predicates::orient3d_by_determinant(&ea, &eb, &ec, &ed);
        assert_eq!(got, want, "round {round}");
        if round % 4 < 2 {
            assert_eq!(got, Sign::Zero);
        }
    }
}

#[test]
fn default_scene_equals_the_exact_kernel() {
    use crate::{scene_shadows, Construction, Scene};
    let scene = Scene::from_json(crate::DEFAULT_SCENE).unwrap();
    let filtered = scene.convert::<Filtered>();
    let out = scene_shadows(&filtered, Construction::HullIntersection).unwrap();
    let exact = scene_shadows(&scene, Construction::HullIntersection).unwrap();
    assert_eq!(out.len(), exact.len());
    for (a, b) in out.iter().zip(&exact) {
        assert_eq!(a.case, b.case);
        let pa: Vec<Point3<Rational>> = a.penumbra.iter().map(rp3).collect();
        assert_eq!(pa, b.penumbra);
        let ua: Vec<Point3<Rational>> = a.umbra.iter().map(rp3).collect();
        assert_eq!(ua, b.umbra);
    }
}
