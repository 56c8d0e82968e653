//! The combined regions as `penumbra-regions/1` JSON and as SVG
//! (docs/formats.md, "penumbra-regions/1"), and point locations as
//! `penumbra-locate/1`.
//!
//! Arcs are written in the receiver's chart (u, v) with exact rational
//! coefficients. An arc's ends are exact algebraic points named by their
//! abscissa in the decomposition's sheared chart (`x = u + shear v`, the
//! receiver's `shear`), rational or a root of a square-free polynomial of
//! degree two to four (conic-conic meets) with an isolating interval, on
//! the arc's branch; each end also has a
//! certified binary64 box of its chart coordinates.

use crate::io::number::{nearest_f64, to_exact_string};
use crate::io::xml::escape;
use crate::kernel::{Point3, Rational, Scalar, Sign};
use crate::model::scene::Scene;
use crate::regions::algebra::Iv;
use crate::regions::algebraic::Real;
use crate::regions::curves::Curve;
use crate::regions::{Component, Location, Piece, ReceiverRegions};
use crate::shadow::PointClass;
use serde_json::{json, Map, Value};

/// The format name.
pub const REGIONS_FORMAT: &str = "penumbra-regions/1";
/// The point location format name.
pub const LOCATE_FORMAT: &str = "penumbra-locate/1";

fn s(q: &Rational) -> Value {
    json!(to_exact_string(q))
}

fn f64v(v: f64) -> Value {
    serde_json::Number::from_f64(v)
        .map(Value::Number)
        .unwrap_or(Value::Null)
}

fn real_json(x: &Real) -> Value {
    match x.as_rational() {
        Some(r) => json!({ "rational": to_exact_string(r) }),
        None => {
            let (lo, hi) = x.isolating_interval();
            json!({
                "polynomial": x.polynomial().iter().map(s).collect::<Vec<_>>(),
                "interval": [s(&lo), s(&hi)],
            })
        }
    }
}

fn point_json(p: &Point3<Rational>) -> Value {
    json!([s(&p.x), s(&p.y), s(&p.z)])
}

/// The lower-case name of a class.
pub fn class_name(c: PointClass) -> &'static str {
    match c {
        PointClass::Lit => "lit",
        PointClass::Penumbra => "penumbra",
        PointClass::Umbra => "umbra",
    }
}

/// Chart-coordinate enclosures of the point of a branch at a sheared
/// abscissa.
fn end_box(r: &ReceiverRegions, piece: &Piece, x: &Real) -> (Iv, Iv) {
    let xi = x.interval();
    let y = r.curves[piece.branch.curve].branch_interval(piece.branch.sign, xi);
    let k = Iv::of(&r.shear);
    (xi.minus(k.times(y)), y)
}

fn arc_json(r: &ReceiverRegions, piece: &Piece) -> Value {
    let curve = &r.curves[piece.branch.curve];
    let chart = curve.sheared(&r.shear).normalized();
    let end = |x: &Real| {
        let (u, v) = end_box(r, piece, x);
        json!({
            "sheared_x": real_json(x),
            "f64": [f64v(u.mid()), f64v(v.mid())],
            "box": [[f64v(u.lo), f64v(u.hi)], [f64v(v.lo), f64v(v.hi)]],
        })
    };
    json!({
        "kind": if curve.is_line() { "segment" } else { "conic" },
        "curve": chart.c.iter().map(s).collect::<Vec<_>>(),
        "branch": piece.branch.sign,
        "from": end(&piece.x0),
        "to": end(&piece.x1),
    })
}

/// Merge a component's pieces into arcs (consecutive pieces of one branch
/// between the same two components) and chain them into cycles by their
/// ends; pieces whose ends cannot be matched are listed in a last,
/// open chain.
fn boundary_cycles(r: &ReceiverRegions, comp: &Component) -> (Vec<Vec<Piece>>, bool) {
    let mut arcs: Vec<Piece> = Vec::new();
    let mut pieces: Vec<&Piece> = comp.pieces.iter().map(|&i| &r.pieces[i]).collect();
    pieces.sort_by(|a, b| {
        (a.branch.curve, a.branch.sign)
            .cmp(&(b.branch.curve, b.branch.sign))
            .then(a.x0.cmp_exact(&b.x0))
    });
    for p in pieces {
        if let Some(last) = arcs.last_mut() {
            if last.branch == p.branch
                && last.below == p.below
                && last.above == p.above
                && last.x1.cmp_exact(&p.x0) == std::cmp::Ordering::Equal
            {
                last.x1 = p.x1.clone();
                continue;
            }
        }
        arcs.push(p.clone());
    }
    // chain by end boxes
    let ends: Vec<[(Iv, Iv); 2]> = arcs
        .iter()
        .map(|a| [end_box(r, a, &a.x0), end_box(r, a, &a.x1)])
        .collect();
    let meets = |a: &(Iv, Iv), b: &(Iv, Iv)| {
        let grow = |v: Iv| {
            let e = 1e-9 * (1.0 + v.lo.abs().max(v.hi.abs()));
            Iv {
                lo: v.lo - e,
                hi: v.hi + e,
            }
        };
        grow(a.0).meets(b.0) && grow(a.1).meets(b.1)
    };
    let mut used = vec![false; arcs.len()];
    let mut cycles = Vec::new();
    let mut closed = true;
    for start in 0..arcs.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let mut cycle = vec![arcs[start].clone()];
        let first = ends[start][0];
        let mut cur = ends[start][1];
        loop {
            if meets(&cur, &first) && cycle.len() > 1 {
                break;
            }
            let next = (0..arcs.len()).filter(|&j| !used[j]).find_map(|j| {
                if meets(&cur, &ends[j][0]) {
                    Some((j, false))
                } else if meets(&cur, &ends[j][1]) {
                    Some((j, true))
                } else {
                    None
                }
            });
            match next {
                Some((j, reversed)) => {
                    used[j] = true;
                    let mut a = arcs[j].clone();
                    cur = ends[j][if reversed { 0 } else { 1 }];
                    if reversed {
                        std::mem::swap(&mut a.x0, &mut a.x1);
                    }
                    cycle.push(a);
                }
                None => {
                    if !meets(&cur, &first) {
                        closed = false;
                    }
                    break;
                }
            }
        }
        cycles.push(cycle);
    }
    (cycles, closed)
}

fn component_json(scene: &Scene<Rational>, r: &ReceiverRegions, c: &Component) -> Value {
    let _ = scene;
    let (cycles, closed) = boundary_cycles(r, c);
    let boundary: Vec<Value> = cycles
        .iter()
        .map(|cy| Value::Array(cy.iter().map(|p| arc_json(r, p)).collect()))
        .collect();
    let rel = (c.area.hi - c.area.lo) / c.area.lo.abs().max(f64::MIN_POSITIVE);
    json!({
        "sample": point_json(&c.sample),
        "sample_f64": [f64v(nearest_f64(&c.sample.x)), f64v(nearest_f64(&c.sample.y)), f64v(nearest_f64(&c.sample.z))],
        "area": [f64v(c.area.lo), f64v(c.area.hi)],
        "area_relative_width": f64v(rel),
        "cells": c.cells,
        "boundary": boundary,
        "cycles_closed": closed,
    })
}

/// The regions document.
pub fn regions_json(scene: &Scene<Rational>, regions: &[ReceiverRegions]) -> Value {
    let receivers: Vec<Value> = regions
        .iter()
        .map(|r| {
            let mut classes = Map::new();
            for c in [PointClass::Lit, PointClass::Penumbra, PointClass::Umbra] {
                classes.insert(
                    class_name(c).into(),
                    Value::Array(r.of_class(c).map(|k| component_json(scene, r, k)).collect()),
                );
            }
            let meets = r.conic_meets();
            json!({
                "name": scene.receivers[r.receiver].name,
                "shear": s(&r.shear),
                "curves": r.curves.len(),
                "cells": r.cells.len(),
                "conic_meets": {
                    "events": meets.0,
                    "degree_above_two": meets.1,
                },
                "classes": classes,
            })
        })
        .collect();
    json!({ "format": REGIONS_FORMAT, "receivers": receivers })
}

/// One located point.
pub fn location_json(receiver: Option<&str>, loc: &Location) -> Value {
    match (receiver, loc) {
        (Some(name), Location::Class(c)) => json!({"receiver": name, "class": class_name(*c)}),
        (Some(name), Location::Boundary(cs)) => json!({
            "receiver": name,
            "class": "boundary",
            "between": cs.iter().map(|c| class_name(*c)).collect::<Vec<_>>(),
            "closed_class": class_name(crate::regions::closure_class(cs)),
        }),
        _ => json!({"receiver": Value::Null, "class": "off"}),
    }
}

fn fill(c: PointClass) -> &'static str {
    match c {
        PointClass::Lit => "#fff6d5",
        PointClass::Penumbra => "#9a9ab0",
        PointClass::Umbra => "#2a2a3a",
    }
}

/// How a conic arc is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ConicKind {
    Ellipse,
    Parabola,
    Hyperbola,
}

/// The kind of a conic from the exact sign of `B^2 - 4 A C` (a shear does
/// not change it).
fn conic_kind(c: &Curve) -> ConicKind {
    let [a, b, cc, ..] = &c.c;
    let d = b * b - Rational::from_integer(4.into()) * a * cc;
    match d.sign() {
        Sign::Zero => ConicKind::Parabola,
        Sign::Negative => ConicKind::Ellipse,
        Sign::Positive => ConicKind::Hyperbola,
    }
}

/// Where the two lines `p + s dp` and `q + t dq` meet (`None` when nearly
/// parallel).
fn line_meet(p: (f64, f64), dp: (f64, f64), q: (f64, f64), dq: (f64, f64)) -> Option<(f64, f64)> {
    let den = dp.0 * dq.1 - dp.1 * dq.0;
    let scale = (dp.0.hypot(dp.1)) * (dq.0.hypot(dq.1));
    if den.abs() <= 1e-9 * scale {
        return None;
    }
    let s = ((q.0 - p.0) * dq.1 - (q.1 - p.1) * dq.0) / den;
    Some((p.0 + s * dp.0, p.1 + s * dp.1))
}

/// One conic arc of the sheared chart, from `a` to `b` (abscissas), as SVG
/// path commands (after an `M` or `L` to its start) and the bound on its
/// deviation from the exact arc, in pixels (0 for the exact kinds);
/// `None` when the construction fails (the caller draws a polyline).
fn conic_path(
    curve: &Curve,
    shear: &Rational,
    p: &Piece,
    to_svg: &dyn Fn(f64, f64) -> (f64, f64),
    scale: f64,
) -> Option<(String, f64)> {
    let at = |x: f64| curve.branch_interval(p.branch.sign, Iv::point(x)).mid();
    let cf: Vec<f64> = curve.c.iter().map(nearest_f64).collect();
    let (a, b) = (p.x0.to_f64(), p.x1.to_f64());
    let (pa, pb) = ((a, at(a)), (b, at(b)));
    if ![pa.1, pb.1].iter().all(|v| v.is_finite()) {
        return None;
    }
    // the tangent direction at (x, y): perpendicular to the gradient
    let tangent = |(x, y): (f64, f64)| {
        let gx = 2.0 * cf[0] * x + cf[1] * y + cf[3];
        let gy = cf[1] * x + 2.0 * cf[2] * y + cf[4];
        (-gy, gx)
    };
    match conic_kind(curve) {
        ConicKind::Ellipse => {
            // SVG's elliptical arc: radii and rotation of the conic in the
            // picture (the chart's curve, mapped by a similarity with a
            // reflection), the flags from a point in the middle of the arc
            let chart = curve.sheared(shear);
            let c: Vec<f64> = chart.c.iter().map(nearest_f64).collect();
            let det = 4.0 * c[0] * c[2] - c[1] * c[1];
            let cu = (c[1] * c[4] - 2.0 * c[2] * c[3]) / det;
            let cv = (c[1] * c[3] - 2.0 * c[0] * c[4]) / det;
            let f0 = 0.5 * (c[3] * cu + c[4] * cv) + c[5];
            let th = 0.5 * c[1].atan2(c[0] - c[2]);
            let (sn, cs) = th.sin_cos();
            let l1 = c[0] * cs * cs + c[1] * sn * cs + c[2] * sn * sn;
            let l2 = c[0] * sn * sn - c[1] * sn * cs + c[2] * cs * cs;
            let (r1, r2) = ((-f0 / l1).sqrt() * scale, (-f0 / l2).sqrt() * scale);
            if !(r1.is_finite() && r2.is_finite()) {
                return None;
            }
            let m = 0.5 * (a + b);
            let (s0, sm, s1) = (to_svg(pa.0, pa.1), to_svg(m, at(m)), to_svg(pb.0, pb.1));
            let centre = {
                // the centre in the picture: (u, v) to (x, y) is x = u + k v
                let k = nearest_f64(shear);
                to_svg(cu + k * cv, cv)
            };
            let side = |q: (f64, f64)| (s1.0 - s0.0) * (q.1 - s0.1) - (s1.1 - s0.1) * (q.0 - s0.0);
            let large = side(centre) * side(sm) > 0.0;
            let sweep = (sm.0 - s0.0) * (s1.1 - sm.1) - (sm.1 - s0.1) * (s1.0 - sm.0) > 0.0;
            Some((
                format!(
                    "A{:.3},{:.3} {:.4} {} {} {:.3},{:.3} ",
                    r1,
                    r2,
                    -th.to_degrees(),
                    u8::from(large),
                    u8::from(sweep),
                    s1.0,
                    s1.1
                ),
                0.0,
            ))
        }
        ConicKind::Parabola => {
            // a parabolic arc is a quadratic Bezier curve: the control
            // point is where the end tangents meet
            let c1 = line_meet(pa, tangent(pa), pb, tangent(pb))?;
            let (q, e) = (to_svg(c1.0, c1.1), to_svg(pb.0, pb.1));
            Some((
                format!("Q{:.3},{:.3} {:.3},{:.3} ", q.0, q.1, e.0, e.1),
                0.0,
            ))
        }
        ConicKind::Hyperbola => {
            // a chain of quadratic Bezier curves with the control points of
            // the exact rational quadratic arcs (weight w, found from the
            // shoulder point where the conic meets the line from the
            // chord's midpoint to the control point). For the same control
            // points the two curves differ by
            // 2 (w - 1) t (1 - t) (P1 - B(t)) / D(t), D = 1 + 2 (w - 1) t (1 - t)
            // >= min(1, (1 + w) / 2), and |P1 - B(t)| is at most the longer
            // of |P1 - P0| and |P1 - P2|: the deviation is at most
            // |w - 1| / 2 max(|P1 - P0|, |P1 - P2|) / min(1, (1 + w) / 2).
            let g = |x: f64, y: f64| {
                cf[0] * x * x + cf[1] * x * y + cf[2] * y * y + cf[3] * x + cf[4] * y + cf[5]
            };
            let mut n = 1usize;
            loop {
                let mut d = String::new();
                let mut worst: f64 = 0.0;
                let mut ok = true;
                for i in 0..n {
                    let x0 = a + (b - a) * i as f64 / n as f64;
                    let x1 = a + (b - a) * (i + 1) as f64 / n as f64;
                    let (p0, p2) = ((x0, at(x0)), (x1, at(x1)));
                    let Some(p1) = line_meet(p0, tangent(p0), p2, tangent(p2)) else {
                        ok = false;
                        break;
                    };
                    let qm = (0.5 * (p0.0 + p2.0), 0.5 * (p0.1 + p2.1));
                    let dir = (p1.0 - qm.0, p1.1 - qm.1);
                    // g(qm + l dir) = a2 l^2 + a1 l + a0, a root in (0, 1)
                    let a0 = g(qm.0, qm.1);
                    let a2 = cf[0] * dir.0 * dir.0 + cf[1] * dir.0 * dir.1 + cf[2] * dir.1 * dir.1;
                    let a1 = g(qm.0 + dir.0, qm.1 + dir.1) - a0 - a2;
                    let disc = a1 * a1 - 4.0 * a2 * a0;
                    let roots = if a2 == 0.0 {
                        vec![-a0 / a1]
                    } else if disc >= 0.0 {
                        let sq = disc.sqrt();
                        vec![(-a1 - sq) / (2.0 * a2), (-a1 + sq) / (2.0 * a2)]
                    } else {
                        vec![]
                    };
                    let Some(l) = roots.into_iter().find(|l| *l > 0.0 && *l < 1.0) else {
                        ok = false;
                        break;
                    };
                    let w = l / (1.0 - l);
                    let (s0, s1, s2) = (to_svg(p0.0, p0.1), to_svg(p1.0, p1.1), to_svg(p2.0, p2.1));
                    let reach = (s1.0 - s0.0)
                        .hypot(s1.1 - s0.1)
                        .max((s1.0 - s2.0).hypot(s1.1 - s2.1));
                    let bound = (w - 1.0).abs() / 2.0 * reach / (1.0f64).min(0.5 * (1.0 + w));
                    worst = worst.max(bound);
                    d.push_str(&format!(
                        "Q{:.3},{:.3} {:.3},{:.3} ",
                        s1.0, s1.1, s2.0, s2.1
                    ));
                }
                if ok && worst <= HYPERBOLA_TOLERANCE_PX {
                    // the binary64 rounding of the construction and the
                    // three decimals written add at most about 0.001 px
                    return Some((d, worst + 0.001));
                }
                if n >= 1024 {
                    return None;
                }
                n *= 2;
            }
        }
    }
}

/// Hyperbolic arcs are subdivided until each quadratic piece is within
/// this many pixels of the exact arc.
const HYPERBOLA_TOLERANCE_PX: f64 = 0.05;

/// An SVG of each receiver's regions: components filled by class, boundary
/// arcs stroked. Segments are straight lines; elliptic arcs are SVG
/// elliptical arcs and parabolic arcs quadratic Bezier curves (both exact
/// curves, up to the binary64 coordinates written); hyperbolic arcs are
/// chains of quadratic Bezier curves within a stated distance of the exact
/// arc (`HYPERBOLA_TOLERANCE_PX` and the bound in the file's comment). An
/// arc the construction cannot draw falls back to a 64-point polyline, and
/// the file says so.
pub fn regions_svg(scene: &Scene<Rational>, regions: &[ReceiverRegions]) -> String {
    let mut body = String::new();
    let mut y_off = 0.0;
    let width = 800.0;
    let mut counts = [0usize; 4]; // ellipse, parabola, hyperbola, polyline
    let mut worst: f64 = 0.0;
    for r in regions {
        let rec = &scene.receivers[r.receiver];
        let us: Vec<f64> = rec.polygon.iter().map(|p| nearest_f64(&p.x)).collect();
        let vs: Vec<f64> = rec.polygon.iter().map(|p| nearest_f64(&p.y)).collect();
        let (u0, u1) = us
            .iter()
            .fold((f64::MAX, f64::MIN), |a, &v| (a.0.min(v), a.1.max(v)));
        let (v0, v1) = vs
            .iter()
            .fold((f64::MAX, f64::MIN), |a, &v| (a.0.min(v), a.1.max(v)));
        let scale = width / (u1 - u0).max(1e-300);
        let height = (v1 - v0) * scale;
        let k = nearest_f64(&r.shear);
        let top = y_off + 20.0;
        let to_svg = move |x: f64, y: f64| {
            let u = x - k * y;
            ((u - u0) * scale, top + (v1 - y) * scale)
        };
        let branch_pts = |p: &Piece, n: usize| -> Vec<(f64, f64)> {
            r.piece_points(p, n)
                .into_iter()
                .map(|(x, y)| to_svg(x, y))
                .collect()
        };
        body.push_str(&format!(
            "<text x=\"4\" y=\"{:.1}\" font-size=\"14\">{} (lit / penumbra / umbra)</text>\n",
            y_off + 14.0,
            escape(&rec.name)
        ));
        let mut comps: Vec<&Component> = r.components.iter().collect();
        comps.sort_by_key(|c| crate::regions::class_rank(c.class));
        for comp in comps {
            let (cycles, _) = boundary_cycles(r, comp);
            let mut d = String::new();
            for cy in &cycles {
                let mut first = true;
                for p in cy {
                    let curve = &r.curves[p.branch.curve];
                    let start = branch_pts(p, 1)[0];
                    d.push_str(&format!(
                        "{}{:.3},{:.3} ",
                        if first { "M" } else { "L" },
                        start.0,
                        start.1
                    ));
                    first = false;
                    if curve.is_line() {
                        let e = branch_pts(p, 1)[1];
                        d.push_str(&format!("L{:.3},{:.3} ", e.0, e.1));
                        continue;
                    }
                    match conic_path(curve, &r.shear, p, &to_svg, scale) {
                        Some((cmds, bound)) => {
                            d.push_str(&cmds);
                            counts[match conic_kind(curve) {
                                ConicKind::Ellipse => 0,
                                ConicKind::Parabola => 1,
                                ConicKind::Hyperbola => 2,
                            }] += 1;
                            worst = worst.max(bound);
                        }
                        None => {
                            for (x, y) in branch_pts(p, 64).into_iter().skip(1) {
                                d.push_str(&format!("L{x:.3},{y:.3} "));
                            }
                            counts[3] += 1;
                        }
                    }
                }
                d.push_str("Z ");
            }
            body.push_str(&format!(
                "<path d=\"{d}\" fill=\"{}\" fill-rule=\"evenodd\" stroke=\"#c03030\" stroke-width=\"0.8\"/>\n",
                fill(comp.class)
            ));
        }
        y_off += height + 40.0;
    }
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{:.0}\" viewBox=\"0 0 {width} {:.0}\">\n\
         <!-- penumbra regions (the exact arcs are in the penumbra-regions/1 JSON). Segments: straight lines. \
         Elliptic arcs ({}): SVG elliptical arcs, exact curves. Parabolic arcs ({}): quadratic Bezier curves, exact \
         curves. Hyperbolic arcs ({}): chains of quadratic Bezier curves, APPROXIMATE, each within {:.3} px of the \
         exact arc (bound derived from the exact rational quadratic arc with the same control points). Polylines \
         (constructions that failed, 64 points per arc, APPROXIMATE): {}. All coordinates are binary64 values \
         written to 0.001 px. -->\n<title>penumbra regions: segments, elliptic and parabolic arcs exact; \
         hyperbolic arcs within {:.3} px</title>\n{body}</svg>\n",
        y_off, y_off, counts[0], counts[1], counts[2], worst, counts[3], worst
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::regions::curves::Branch;
    use num_bigint::BigInt;

    fn q(n: i64, d: i64) -> Rational {
        Rational::new(BigInt::from(n), BigInt::from(d))
    }

    fn piece(sign: i8, x0: Rational, x1: Rational) -> Piece {
        Piece {
            branch: Branch { curve: 0, sign },
            x0: Real::rational(x0),
            x1: Real::rational(x1),
            below: None,
            above: None,
        }
    }

    fn curve(c: [(i64, i64); 6]) -> Curve {
        Curve {
            c: c.map(|(n, d)| q(n, d)),
        }
    }

    fn numbers(cmds: &str) -> Vec<f64> {
        cmds.split(|c: char| c == ' ' || c == ',' || c.is_ascii_alphabetic())
            .filter(|t| !t.is_empty())
            .map(|t| t.parse().expect("number"))
            .collect()
    }

    /// The picture is x right, y up, 100 px per unit.
    fn to_svg(x: f64, y: f64) -> (f64, f64) {
        (100.0 * x, -100.0 * y)
    }

    /// The unit circle's upper arc from x = -3/5 to 3/5 (through (0, 1)) is
    /// the minor arc, left to right over the top: clockwise on the screen,
    /// so large-arc 0 and sweep 1; the lower arc sweeps the other way. A
    /// tilted ellipse x^2 + x y + y^2 = 1: the written radii and rotation
    /// describe an ellipse through both ends of the arc (checked by the
    /// ellipse's own equation, independently of the construction).
    #[test]
    fn elliptic_arcs_are_svg_arcs() {
        let circle = curve([(1, 1), (0, 1), (1, 1), (0, 1), (0, 1), (-1, 1)]);
        let zero = q(0, 1);
        let (cmd, dev) =
            conic_path(&circle, &zero, &piece(1, q(-3, 5), q(3, 5)), &to_svg, 100.0).expect("arc");
        assert_eq!(dev, 0.0);
        assert!(cmd.starts_with('A'), "{cmd}");
        let v = numbers(&cmd);
        assert!(
            (v[0] - 100.0).abs() < 1e-9 && (v[1] - 100.0).abs() < 1e-9,
            "{v:?}"
        );
        assert_eq!((v[3], v[4]), (0.0, 1.0));
        assert!((v[5] - 60.0).abs() < 1e-9 && (v[6] + 80.0).abs() < 1e-9);
        let (cmd, _) = conic_path(
            &circle,
            &zero,
            &piece(-1, q(-3, 5), q(3, 5)),
            &to_svg,
            100.0,
        )
        .expect("arc");
        let v = numbers(&cmd);
        assert_eq!((v[3], v[4]), (0.0, 0.0));
        assert!((v[6] - 80.0).abs() < 1e-9);
        // tilted: centre (0, 0); ends at x = -1/2 and 1/2 of the upper branch
        let tilted = curve([(1, 1), (1, 1), (1, 1), (0, 1), (0, 1), (-1, 1)]);
        let p = piece(1, q(-1, 2), q(1, 2));
        let (cmd, _) = conic_path(&tilted, &zero, &p, &to_svg, 100.0).expect("arc");
        let v = numbers(&cmd);
        let (r1, r2, phi) = (v[0], v[1], v[2].to_radians());
        let on = |(x, y): (f64, f64)| {
            // rotate by -phi about the centre (the origin), then the axes
            let (s, c) = phi.sin_cos();
            let (u, w) = (c * x + s * y, -s * x + c * y);
            (u / r1).powi(2) + (w / r2).powi(2)
        };
        // the branch y = (-x + sqrt(4 - 3 x^2)) / 2 at x = -1/2 and 1/2 (the
        // file writes radii to 0.001 px and the angle to 1e-4 degrees)
        let y = |x: f64| (-x + (4.0 - 3.0 * x * x).sqrt()) / 2.0;
        for x in [-0.5, 0.5] {
            assert!(
                (on(to_svg(x, y(x))) - 1.0).abs() < 1e-4,
                "{x}: {}",
                on(to_svg(x, y(x)))
            );
        }
        // and its points on the diagonals: x = y = t with 3 t^2 = 1, and
        // x = -y = t with t^2 = 1
        let t = 1.0 / 3f64.sqrt();
        assert!((on(to_svg(t, t)) - 1.0).abs() < 1e-4);
        assert!((on(to_svg(1.0, -1.0)) - 1.0).abs() < 1e-4);
    }

    /// y^2 = x from (1, 1) to (4, 2): the end tangents (slopes 1/2 and 1/4)
    /// meet at (2, 3/2), the control point of the exact quadratic arc.
    #[test]
    fn parabolic_arcs_are_quadratic_beziers() {
        let parabola = curve([(0, 1), (0, 1), (1, 1), (-1, 1), (0, 1), (0, 1)]);
        let (cmd, dev) = conic_path(
            &parabola,
            &q(0, 1),
            &piece(1, q(1, 1), q(4, 1)),
            &to_svg,
            100.0,
        )
        .expect("arc");
        assert_eq!(dev, 0.0);
        assert!(cmd.starts_with('Q'));
        let v = numbers(&cmd);
        let want = [200.0, -150.0, 400.0, -200.0];
        for (a, b) in v.iter().zip(want) {
            assert!((a - b).abs() < 1e-6, "{v:?}");
        }
    }

    /// y^2 - x^2 = 1 from x = -2 to 3 (upper branch): every quadratic
    /// piece, sampled, stays within the stated deviation of the exact curve
    /// y = sqrt(x^2 + 1), and the deviation is within the tolerance.
    #[test]
    fn hyperbolic_arcs_stay_within_the_stated_bound() {
        let hyperbola = curve([(-1, 1), (0, 1), (1, 1), (0, 1), (0, 1), (-1, 1)]);
        let (cmd, dev) = conic_path(
            &hyperbola,
            &q(0, 1),
            &piece(1, q(-2, 1), q(3, 1)),
            &to_svg,
            100.0,
        )
        .expect("arc");
        assert!(dev > 0.0 && dev <= HYPERBOLA_TOLERANCE_PX + 0.001, "{dev}");
        let v = numbers(&cmd);
        assert!(v.len() >= 8 && v.len() % 4 == 0);
        let mut start = to_svg(-2.0, 5f64.sqrt());
        for c in v.chunks(4) {
            let (p1, p2) = ((c[0], c[1]), (c[2], c[3]));
            for i in 0..=50 {
                let t = i as f64 / 50.0;
                let b = |a: f64, m: f64, e: f64| {
                    (1.0 - t) * (1.0 - t) * a + 2.0 * t * (1.0 - t) * m + t * t * e
                };
                let (x, y) = (
                    b(start.0, p1.0, p2.0) / 100.0,
                    -b(start.1, p1.1, p2.1) / 100.0,
                );
                // the distance to the curve, to first order: the vertical
                // gap times the cosine of the slope angle
                let gap = (y - (x * x + 1.0).sqrt()).abs() * 100.0;
                let slope = x / (x * x + 1.0).sqrt();
                let dist = gap / (1.0 + slope * slope).sqrt();
                assert!(dist <= dev + 1e-3, "t {t}: {dist} > {dev}");
            }
            start = p2;
        }
    }
}
