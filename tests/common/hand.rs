//! Helpers of the hand-computed scene tests: exact vector arithmetic written
//! independently of the crate's kernel, and an independent loop checker.

#![allow(dead_code)]

use penumbra::io::number::parse_exact_str;
use penumbra::kernel::{Point3, Rational};

pub fn q(s: &str) -> Rational {
    parse_exact_str(s).unwrap_or_else(|e| panic!("bad number {s:?}: {e:?}"))
}

pub fn p3(x: &str, y: &str, z: &str) -> Point3<Rational> {
    Point3::new(q(x), q(y), q(z))
}

pub fn pts(v: &[[&str; 3]]) -> Vec<Point3<Rational>> {
    v.iter().map(|[x, y, z]| p3(x, y, z)).collect()
}

pub fn show(v: &[Point3<Rational>]) -> Vec<String> {
    v.iter()
        .map(|p| format!("({}, {}, {})", p.x, p.y, p.z))
        .collect()
}

pub fn sub(a: &Point3<Rational>, b: &Point3<Rational>) -> [Rational; 3] {
    [
        a.x.clone() - b.x.clone(),
        a.y.clone() - b.y.clone(),
        a.z.clone() - b.z.clone(),
    ]
}

pub fn cross(a: &[Rational; 3], b: &[Rational; 3]) -> [Rational; 3] {
    [
        a[1].clone() * b[2].clone() - a[2].clone() * b[1].clone(),
        a[2].clone() * b[0].clone() - a[0].clone() * b[2].clone(),
        a[0].clone() * b[1].clone() - a[1].clone() * b[0].clone(),
    ]
}

pub fn dot(a: &[Rational; 3], b: &[Rational; 3]) -> Rational {
    a[0].clone() * b[0].clone() + a[1].clone() * b[1].clone() + a[2].clone() * b[2].clone()
}

pub fn as_vec(p: &Point3<Rational>) -> [Rational; 3] {
    [p.x.clone(), p.y.clone(), p.z.clone()]
}

/// Newell normal of a planar polygon: points to the side from which the
/// polygon is seen counter-clockwise (the receiver's lit side).
pub fn newell(v: &[Point3<Rational>]) -> [Rational; 3] {
    let mut n = [q("0"), q("0"), q("0")];
    for i in 0..v.len() {
        let c = cross(&as_vec(&v[i]), &as_vec(&v[(i + 1) % v.len()]));
        for k in 0..3 {
            n[k] = n[k].clone() + c[k].clone();
        }
    }
    n
}

/// Orientation of `p` against the directed edge a -> b, seen from the side
/// `normal` points to: positive when `p` is to the left.
pub fn orient(
    a: &Point3<Rational>,
    b: &Point3<Rational>,
    p: &Point3<Rational>,
    normal: &[Rational; 3],
) -> Rational {
    dot(&cross(&sub(b, a), &sub(p, a)), normal)
}

pub fn lex_key(p: &Point3<Rational>) -> (Rational, Rational, Rational) {
    (p.x.clone(), p.y.clone(), p.z.clone())
}

/// Whether `p` lies in the closed convex polygon `poly` (CCW seen from the
/// side `normal` points to).
pub fn inside_convex(
    p: &Point3<Rational>,
    poly: &[Point3<Rational>],
    normal: &[Rational; 3],
) -> bool {
    let zero = q("0");
    (0..poly.len()).all(|i| orient(&poly[i], &poly[(i + 1) % poly.len()], p, normal) >= zero)
}

/// A non-empty loop: in the plane, at least three distinct vertices, no
/// repeated closing vertex, strictly convex and counter-clockwise seen from
/// the lit side, starting at the lexicographically smallest vertex, inside
/// the receiver polygon.
pub fn check_loop(what: &str, l: &[Point3<Rational>], rec: &[Point3<Rational>]) {
    if l.is_empty() {
        return;
    }
    let n = newell(rec);
    let zero = q("0");
    let n_len = l.len();
    assert!(n_len >= 3, "{what}: degenerate loop {:?}", show(l));
    for (i, p) in l.iter().enumerate() {
        assert_eq!(
            dot(&sub(p, &rec[0]), &n),
            zero,
            "{what}: vertex {i} off the receiver plane: {:?}",
            show(l)
        );
        assert!(
            inside_convex(p, rec, &n),
            "{what}: vertex {i} outside the receiver: {:?}",
            show(l)
        );
        for (j, r) in l.iter().enumerate().skip(i + 1) {
            assert!(
                p != r,
                "{what}: vertices {i} and {j} coincide: {:?}",
                show(l)
            );
        }
    }
    for i in 0..n_len {
        let a = &l[i];
        let b = &l[(i + 1) % n_len];
        for (j, p) in l.iter().enumerate() {
            if j == i || j == (i + 1) % n_len {
                continue;
            }
            assert!(
                orient(a, b, p, &n) > zero,
                "{what}: not strictly convex CCW at edge {i}: {:?}",
                show(l)
            );
        }
    }
    let first = lex_key(&l[0]);
    assert!(
        l.iter().all(|p| lex_key(p) >= first),
        "{what}: does not start at its lexicographically smallest vertex: {:?}",
        show(l)
    );
}
