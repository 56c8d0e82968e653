//! Where each vertex of a pair's clipped loops comes from, and the loops
//! rebuilt from that record alone.
//!
//! On the common path of the pipeline (both light ends lit, the projection
//! regime, the hull-and-intersection construction) every vertex of the
//! clipped penumbra and umbra is one of three things:
//!
//! * the image of an occluder vertex from one end of the light (a vertex of
//!   C1' or C2', which the hull keeps and the clips pass on);
//! * a vertex of the receiver polygon; or
//! * the meet of two lines, each through two such points or through two
//!   earlier meets (the clips build every new vertex from *original* edge
//!   lines, so the depth of this tree is at most two).
//!
//! [`Origin`] is that record. The filtered kernel's certified first pass
//! (`crate::shadow::two_pass`) keeps it with each pair; when the pair's
//! exact values are asked for, [`rebuild`] constructs only the output
//! vertices, with the same constructions in the same order
//! (`central_projection`, `Chart::to_chart`, `line_intersection`,
//! `Chart::lift`), instead of running the whole pair again (projecting
//! every silhouette vertex, deciding the hull, the clips and the case).
//! Every combinatorial decision was already taken, exactly, by the first
//! pass; the values are the same numbers, so the output is identical.

use crate::kernel::constructions::{central_projection, line_intersection};
use crate::kernel::{Point2, Scalar};
use crate::model::scene::Scene;
use crate::shadow::clip::{ClipVertex, Line};
use crate::shadow::pipeline::{loops_pair, Case, PairShadow};

/// Where one point comes from: a node of [`LoopOrigins`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Origin {
    /// The image of occluder vertex `vertex` from the light's end `end`
    /// (0: Q1, 1: Q2) on the receiver plane, in the chart.
    Image {
        /// 0 for Q1, 1 for Q2.
        end: u8,
        /// The occluder vertex.
        vertex: usize,
    },
    /// Vertex `i` of the receiver polygon.
    Receiver(usize),
    /// `line_intersection(p, q, a, b)` of the four points, nodes of the same
    /// record, in that order.
    Meet([usize; 4]),
}

/// The origins of a pair's two clipped chart loops: the nodes (each point
/// once; a meet names earlier nodes) and each loop's vertices as nodes.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct LoopOrigins {
    /// The points the loops are built from.
    pub nodes: Vec<Origin>,
    /// The clipped penumbra's vertices.
    pub penumbra: Vec<usize>,
    /// The clipped umbra's vertices.
    pub umbra: Vec<usize>,
}

impl LoopOrigins {
    /// A record whose first nodes are `nodes` (the points the clips start
    /// from), with empty loops.
    pub fn starting_with(nodes: Vec<Origin>) -> LoopOrigins {
        LoopOrigins {
            nodes,
            ..LoopOrigins::default()
        }
    }

    /// The nodes of the vertices of a clip's result ([`ClipVertex`]), given
    /// those of its subject (`base`) and of its clipper (`clipper(i)`, `m`
    /// vertices), as `crate::shadow::clip::intersect_traced` built them;
    /// each meet is added as a node.
    pub fn through_clip(
        &mut self,
        from: &[ClipVertex],
        base: &[usize],
        m: usize,
        clipper: impl Fn(usize) -> usize,
    ) -> Vec<usize> {
        let nb = base.len();
        let ends = |l: Line| match l {
            Line::Subject(j) => [base[j], base[(j + 1) % nb]],
            Line::Clipper(j) => [clipper(j), clipper((j + 1) % m)],
        };
        from.iter()
            .map(|v| match *v {
                ClipVertex::Subject(i) => base[i],
                ClipVertex::Meet(line, i) => {
                    let [p, q] = ends(line);
                    self.nodes
                        .push(Origin::Meet([p, q, clipper(i), clipper((i + 1) % m)]));
                    self.nodes.len() - 1
                }
            })
            .collect()
    }
}

/// The pair `(ri, oi)` of `scene` with case `case`, its clipped chart loops
/// built from `origins` and lifted as the pipeline lifts them
/// (`loops_pair`), without the unclipped detail. `None` if a construction
/// fails or the record is malformed, which a certified first pass excludes
/// (the caller then runs the pair again).
pub fn rebuild<N: Scalar>(
    scene: &Scene<N>,
    ri: usize,
    oi: usize,
    case: Case,
    origins: &LoopOrigins,
) -> Option<PairShadow<N>> {
    let rec = &scene.receivers[ri];
    let poly = &scene.occluders[oi].polyhedron;
    let plane = rec.chart.plane();
    let ends = [&scene.light.q1, &scene.light.q2];
    // each node at most once, only when a loop needs it
    let mut points: Vec<Option<Point2<N>>> = vec![None; origins.nodes.len()];
    let mut point = |node: usize| -> Option<Point2<N>> {
        // (an explicit stack: a meet's points are earlier nodes)
        let mut stack = vec![node];
        while let Some(&k) = stack.last() {
            if points.get(k)?.is_some() {
                stack.pop();
                continue;
            }
            let p = match origins.nodes[k] {
                Origin::Image { end, vertex } => {
                    let x = poly.vertices().get(vertex)?;
                    let q = ends.get(end as usize)?;
                    rec.chart.to_chart(&central_projection(plane, q, x)?)
                }
                Origin::Receiver(i) => rec.polygon.get(i)?.clone(),
                Origin::Meet(m) => {
                    let missing: Vec<usize> = m
                        .iter()
                        .copied()
                        .filter(|&j| points.get(j).is_some_and(|p| p.is_none()))
                        .collect();
                    if !missing.is_empty() {
                        if missing.iter().any(|&j| j >= k) {
                            return None; // not an earlier node
                        }
                        stack.extend(missing);
                        continue;
                    }
                    let [p, q, a, b] = m.map(|j| points.get(j).cloned().flatten());
                    line_intersection(&p?, &q?, &a?, &b?)?
                }
            };
            points[k] = Some(p);
            stack.pop();
        }
        points[node].clone()
    };
    let pen: Option<Vec<Point2<N>>> = origins.penumbra.iter().map(|&k| point(k)).collect();
    let umb: Option<Vec<Point2<N>>> = origins.umbra.iter().map(|&k| point(k)).collect();
    Some(loops_pair(rec, ri, oi, case, pen?, umb?))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::Rational;
    use crate::shadow::pipeline::{occluder_view, pair_shadow_traced, Construction, PairOptions};
    use crate::testing::families::{sample, Family};

    /// Counts of the kinds of origin reached from a loop's vertices:
    /// images, receiver vertices, meets (each node once).
    fn kinds(o: &LoopOrigins, roots: &[usize], k: &mut [usize; 3]) {
        let mut seen = vec![false; o.nodes.len()];
        let mut todo: Vec<usize> = roots.to_vec();
        while let Some(n) = todo.pop() {
            if std::mem::replace(&mut seen[n], true) {
                continue;
            }
            match o.nodes[n] {
                Origin::Image { .. } => k[0] += 1,
                Origin::Receiver(_) => k[1] += 1,
                Origin::Meet(m) => {
                    k[2] += 1;
                    todo.extend(m);
                }
            }
        }
    }

    /// On every family, each traced pair rebuilt from its origins alone (on
    /// the exact kernel, so the comparison is of exact values) is the pair
    /// the pipeline built: the same case, chart loops and lifted loops,
    /// vertex for vertex. The families reach every kind of origin: images
    /// from both ends, receiver corners, meets of C1' and C2' edges and
    /// meets with the receiver's edges.
    #[test]
    fn pairs_rebuilt_from_their_origins_are_the_pipelines_pairs() {
        let options = PairOptions::loops(Construction::HullIntersection);
        let (mut traced, mut seen) = (0, [0usize; 3]);
        let mut ends = [false; 2];
        for &family in Family::ALL {
            for g in sample(family, 3, 7) {
                let Ok(scene) = crate::model::scene::Scene::<Rational>::from_desc(&g.desc) else {
                    continue;
                };
                for oi in 0..scene.occluders.len() {
                    let poly = &scene.occluders[oi].polyhedron;
                    let Ok(view) = occluder_view(oi, poly, &scene.light) else {
                        continue;
                    };
                    for ri in 0..scene.receivers.len() {
                        let Ok((pair, origins)) =
                            pair_shadow_traced(&scene, ri, oi, &view, options, true)
                        else {
                            continue;
                        };
                        let Some(origins) = origins else { continue };
                        traced += 1;
                        kinds(&origins, &origins.penumbra, &mut seen);
                        kinds(&origins, &origins.umbra, &mut seen);
                        for &n in origins.penumbra.iter().chain(&origins.umbra) {
                            if let Origin::Image { end, .. } = origins.nodes[n] {
                                ends[end as usize] = true;
                            }
                        }
                        let what = format!("{} occluder {oi} receiver {ri}", family.name());
                        let back = rebuild(&scene, ri, oi, pair.case, &origins)
                            .unwrap_or_else(|| panic!("{what}: not rebuilt"));
                        assert_eq!(back.case, pair.case, "{what}");
                        assert_eq!(back.penumbra_chart, pair.penumbra_chart, "{what}");
                        assert_eq!(back.umbra_chart, pair.umbra_chart, "{what}");
                        assert_eq!(back.penumbra, pair.penumbra, "{what}");
                        assert_eq!(back.umbra, pair.umbra, "{what}");
                        assert!(back.detail.is_none());
                    }
                }
            }
        }
        assert!(traced > 50, "{traced} pairs traced");
        assert!(seen.iter().all(|&n| n > 0), "kinds seen: {seen:?}");
        assert_eq!(ends, [true, true]);
    }

    /// With the detail asked for, or another construction, nothing is
    /// traced (the rebuilt pair has no detail to give).
    #[test]
    fn only_the_loops_of_the_hull_construction_are_traced() {
        let scene = crate::model::scene::Scene::<Rational>::from_json(crate::DEFAULT_SCENE)
            .expect("the default scene");
        let view = occluder_view(0, &scene.occluders[0].polyhedron, &scene.light).unwrap();
        let run = |o: PairOptions| pair_shadow_traced(&scene, 0, 0, &view, o, true).unwrap().1;
        assert!(run(PairOptions::loops(Construction::HullIntersection)).is_some());
        assert!(run(PairOptions::loops(Construction::Strings)).is_none());
        assert!(run(PairOptions::loops(Construction::Volumes)).is_none());
        assert!(run(Construction::HullIntersection.into()).is_none());
    }
}
