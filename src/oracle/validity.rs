//! Is a candidate loop a valid region of the shadow format? Exact checks on
//! the loop projected into the receiver chart along the chart's dropped axis:
//! repeated vertices, simplicity (every pair of edges tested with `orient2d`
//! segment predicates), orientation, convexity, the canonical start vertex,
//! and the exact distance of every vertex as written from the receiver plane.

use super::approx::{orient2d_f, Cycle};
use super::geom::{point3, twice_area_of, Metric, P2, P3};
use super::{Defect, Findings, Note, Orientation, Region};
use crate::io::output::area_squared_exact;
use crate::kernel::{cmp_rational, Rational, Sign};
use crate::model::scene::Receiver;
use num_traits::{Signed, Zero};

/// What the validity checks found about one candidate loop.
#[derive(Debug, Clone)]
pub(crate) struct Analysis {
    /// The vertices as written.
    pub raw: Vec<P3>,
    /// The chart cycle (consecutive repeated vertices removed), with the
    /// enclosures of its points and edges for filtered predicates.
    pub cycle: Cycle,
    /// For each cycle vertex, the index of the written vertex.
    pub raw_index: Vec<usize>,
    /// Simple polygon (or a degenerate region of at most two points).
    pub simple: bool,
    /// The candidate region (trace plus nonzero winding) is known convex.
    pub convex_region: bool,
    /// Orientation of the chart cycle (sign of its shoelace area).
    pub orientation: Orientation,
    /// Twice the signed chart area.
    pub twice_area: Rational,
    /// Largest squared distance of a written vertex from the receiver plane,
    /// and that vertex.
    pub off_plane: Option<(Rational, usize)>,
}

/// Analyses one candidate loop; defects and notes are appended.
pub(crate) fn analyse(
    region: Region,
    rec: &Receiver<Rational>,
    metric: &Metric,
    vertices: &[[Rational; 3]],
    declared_area_sq: Option<&Rational>,
    dist_sq: Option<&Rational>,
    found: &mut Findings,
) -> Analysis {
    let beyond = |d: &Rational| dist_sq.is_some_and(|t| cmp_rational(d, t).is_gt());
    let raw: Vec<P3> = vertices.iter().map(point3).collect();
    let plane = rec.chart.plane();
    let nn = plane.normal.dot(&plane.normal);
    let mut off_plane: Option<(Rational, usize)> = None;
    for (i, p) in raw.iter().enumerate() {
        let e = plane.eval(p);
        let d = &e * &e / &nn;
        if off_plane
            .as_ref()
            .is_none_or(|(m, _)| cmp_rational(&d, m).is_gt())
        {
            off_plane = Some((d, i));
        }
    }
    if let Some((d, i)) = &off_plane {
        if beyond(d) {
            found.defects.push(Defect::OffPlane {
                region,
                vertex: *i,
                distance_sq: d.clone(),
            });
        }
    }
    if raw.iter().any(|p| p.lex_cmp(&raw[0]).is_lt()) {
        found.notes.push(Note::NotCanonicalStart { region });
    }
    if let Some(declared) = declared_area_sq {
        let computed = area_squared_exact(&raw);
        if &computed != declared {
            found.notes.push(Note::AreaSqMismatch {
                region,
                declared: declared.clone(),
                computed,
            });
        }
    }

    // The chart cycle without consecutive repetitions.
    let mut cycle: Vec<P2> = Vec::with_capacity(raw.len());
    let mut raw_index = Vec::with_capacity(raw.len());
    for (i, p) in raw.iter().enumerate() {
        let c = rec.chart.to_chart(p);
        if cycle.last() == Some(&c) {
            found.notes.push(Note::RepeatedVertex { region, vertex: i });
            continue;
        }
        cycle.push(c);
        raw_index.push(i);
    }
    while cycle.len() > 1 && cycle.first() == cycle.last() {
        cycle.pop();
        if let Some(i) = raw_index.pop() {
            found.notes.push(Note::RepeatedVertex { region, vertex: i });
        }
    }
    let n = cycle.len();
    // The exact signs below are filtered by the points' enclosures (the
    // cycle's own), with the exact fallback on unreduced fractions; the
    // area is summed on those fractions and reduced once.
    let cycle = Cycle::new(cycle);
    let ta = twice_area_of(&cycle.fr);
    let mut out = Analysis {
        raw,
        cycle,
        raw_index,
        simple: true,
        convex_region: true,
        orientation: Orientation::of(&ta),
        twice_area: ta,
        off_plane,
    };
    if n <= 2 {
        return out;
    }
    let f = &out.cycle;
    let c = &f.pts;
    let at = |k: usize| (&f.pts[k], &f.apx[k]);
    let orient = |i: usize, j: usize, k: usize| orient2d_f(at(i), at(j), at(k));
    if out.twice_area.is_zero() && (2..n).all(|k| orient(0, 1, k) == Sign::Zero) {
        found.defects.push(Defect::Degenerate { region });
        out.simple = false;
        return out; // the trace is a segment: still a convex set
    }
    'pairs: for i in 0..n {
        for j in i + 1..n {
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            let meets = if adjacent {
                // the two edges a -> b -> c share b; they overlap when they
                // fold back on each other
                let (ia, ib, ic) = if j == i + 1 {
                    (i, j, (j + 1) % n)
                } else {
                    (n - 1, 0, 1)
                };
                let (a, b, cc) = (&c[ia], &c[ib], &c[ic]);
                orient(ia, ib, ic) == Sign::Zero && b.sub(a).dot(&cc.sub(b)).is_negative()
            } else {
                f.edges_meet(i, j)
            };
            if meets {
                found.defects.push(Defect::SelfIntersecting {
                    region,
                    first_edge: out.raw_index[i],
                    second_edge: out.raw_index[j],
                });
                out.simple = false;
                break 'pairs;
            }
        }
    }
    if !out.simple {
        out.convex_region = false;
        return out;
    }
    let turn = match out.orientation {
        Orientation::Clockwise => {
            found.defects.push(Defect::Clockwise { region });
            Sign::Negative
        }
        _ => Sign::Positive,
    };
    for k in 0..n {
        let (ip, inext) = ((k + n - 1) % n, (k + 1) % n);
        let (prev, cur, next) = (&c[ip], &c[k], &c[inext]);
        let t = orient(ip, k, inext);
        let vertex = out.raw_index[k];
        if t == Sign::Zero {
            found.notes.push(Note::CollinearVertex { region, vertex });
        } else if t != turn {
            out.convex_region = false;
            let depth_sq = metric.line_dist2(cur, prev, next);
            if beyond(&depth_sq) {
                found.defects.push(Defect::NonConvex {
                    region,
                    vertex,
                    depth_sq,
                });
            } else {
                found.notes.push(Note::SlightlyReflex {
                    region,
                    vertex,
                    depth_sq,
                });
            }
        }
    }
    out
}
