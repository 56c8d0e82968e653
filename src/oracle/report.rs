//! The check report as JSON (`penumbra-check/1`) and as a human summary.

use super::{Defect, Region};
use super::{
    DirectedDistance, HausdorffMethod, Interval, LoopReport, Measure, Note, PairReport, Report,
};
use crate::io::number::to_exact_string;
use crate::kernel::Rational;
use serde_json::{json, Map, Value};
use std::fmt::Write;

/// The format tag of the JSON report.
pub const FORMAT: &str = "penumbra-check/1";

fn num(v: f64) -> Value {
    serde_json::Number::from_f64(v)
        .map(Value::Number)
        .unwrap_or(Value::Null)
}

fn exact(q: &Rational) -> Value {
    Value::String(to_exact_string(q))
}

fn measure(m: &Measure, what: &str) -> Value {
    let mut o = Map::new();
    o.insert(format!("{what}_sq"), exact(&m.squared));
    o.insert(what.to_string(), num(m.value));
    Value::Object(o)
}

fn interval(i: &Interval) -> Value {
    json!({
        "lower_sq": exact(&i.lower_sq), "upper_sq": exact(&i.upper_sq),
        "lower": num(i.lower), "upper": num(i.upper), "exact": i.is_exact(),
    })
}

fn directed(d: &DirectedDistance) -> Value {
    let mut v = interval(&d.bound);
    let method = match d.method {
        HausdorffMethod::Vertices => json!({"kind": "vertices"}),
        HausdorffMethod::Subdivision {
            splits,
            budget_exhausted,
            region_pieces,
        } => {
            let mut m = json!({"kind": "subdivision", "splits": splits, "budget_exhausted": budget_exhausted});
            if region_pieces {
                m["start"] = json!("exact-region");
            }
            m
        }
        HausdorffMethod::EmptyRegion => json!({"kind": "empty-region"}),
    };
    v["method"] = method;
    v
}

/// The areas of a loop; the ones not computed are `null`, and
/// `not_computed` (present only then) says why.
fn area_json(l: &LoopReport) -> Value {
    let opt = |m: &Option<Measure>| m.as_ref().map_or(Value::Null, |m| measure(m, "area"));
    let mut v = json!({
        "shoelace": measure(&l.shoelace_area, "area"),
        "candidate": opt(&l.candidate_area),
        "exact": measure(&l.exact_area, "area"),
        "intersection": opt(&l.intersection_area),
        "sym_diff": opt(&l.sym_diff),
        "sym_diff_rel": l.sym_diff_rel.as_ref().map(|r| json!({"exact": exact(&r.exact), "value": num(r.value)})),
    });
    if let Some(n) = &l.areas_not_computed {
        v["not_computed"] = json!({"crossings": n.crossings, "limit": n.limit});
        if let Some(k) = n.slab_edges {
            v["not_computed"]["slab_edges"] = json!(k);
        }
    }
    v
}

fn loop_json(l: &LoopReport) -> Value {
    json!({
        "candidate_vertices": l.candidate_vertices,
        "exact_vertices": l.exact_vertices,
        "simple": l.simple,
        "convex": l.convex,
        "orientation": l.orientation.as_str(),
        "off_plane": l.off_plane.as_ref().map(|(m, i)| {
            let mut v = measure(m, "distance");
            v["vertex"] = json!(i);
            v
        }),
        "area": area_json(l),
        "hausdorff": l.hausdorff.as_ref().map(|h| json!({
            "distance": interval(&h.distance),
            "candidate_to_exact": directed(&h.candidate_to_exact),
            "exact_to_candidate": directed(&h.exact_to_candidate),
        })),
        "vertex_deviation": l.vertex_deviation.as_ref().map(|v| json!({
            "worst": measure(&v.worst, "distance"),
            "candidate_to_exact": measure(&v.candidate_to_exact, "distance"),
            "worst_candidate_vertex": v.worst_candidate_vertex,
            "exact_to_candidate": measure(&v.exact_to_candidate, "distance"),
            "worst_exact_vertex": v.worst_exact_vertex,
        })),
    })
}

fn defect_json(d: &Defect) -> Value {
    let mut o = Map::new();
    o.insert("kind".into(), json!(d.kind()));
    if let Some(r) = d.region() {
        o.insert("region".into(), json!(r.as_str()));
    }
    match d {
        Defect::ExtraPair {
            index,
            receiver,
            occluder,
            duplicate,
        } => {
            o.insert("index".into(), json!(index));
            o.insert("receiver".into(), json!(receiver));
            o.insert("occluder".into(), json!(occluder));
            o.insert("duplicate".into(), json!(duplicate));
        }
        Defect::WrongCase { expected, found } => {
            o.insert("expected".into(), json!(expected.as_str()));
            o.insert("found".into(), json!(found));
        }
        Defect::SelfIntersecting {
            first_edge,
            second_edge,
            ..
        } => {
            o.insert("edges".into(), json!([first_edge, second_edge]));
        }
        Defect::NonConvex {
            vertex, depth_sq, ..
        } => {
            o.insert("vertex".into(), json!(vertex));
            o.insert("depth_sq".into(), exact(depth_sq));
        }
        Defect::OffPlane {
            vertex,
            distance_sq,
            ..
        } => {
            o.insert("vertex".into(), json!(vertex));
            o.insert("distance_sq".into(), exact(distance_sq));
        }
        Defect::Emptiness {
            candidate_empty,
            zero_area,
            ..
        } => {
            o.insert("candidate_empty".into(), json!(candidate_empty));
            o.insert("zero_area".into(), json!(zero_area));
        }
        Defect::Area {
            sym_diff_sq,
            relative,
            ..
        } => {
            o.insert("sym_diff_sq".into(), exact(sym_diff_sq));
            o.insert(
                "relative".into(),
                relative.as_ref().map_or(Value::Null, exact),
            );
        }
        Defect::Distance {
            lower_sq,
            upper_sq,
            certified,
            ..
        } => {
            o.insert("lower_sq".into(), exact(lower_sq));
            o.insert("upper_sq".into(), exact(upper_sq));
            o.insert("certified".into(), json!(certified));
        }
        Defect::VertexDeviation { distance_sq, .. } => {
            o.insert("distance_sq".into(), exact(distance_sq));
        }
        Defect::TooManyVertices { count, limit, .. } => {
            o.insert("count".into(), json!(count));
            o.insert("limit".into(), json!(limit));
        }
        Defect::BadCoordinate {
            vertex,
            axis,
            problem,
            ..
        } => {
            o.insert("vertex".into(), json!(vertex));
            o.insert("axis".into(), json!(axis));
            o.insert("problem".into(), json!(problem));
        }
        Defect::Samples { mismatched, points } => {
            o.insert("mismatched".into(), json!(mismatched));
            o.insert("points".into(), json!(points));
        }
        _ => {}
    }
    o.insert("message".into(), json!(d.to_string()));
    Value::Object(o)
}

fn note_json(n: &Note) -> Value {
    json!({"kind": n.kind(), "message": n.to_string()})
}

fn pair_json(p: &PairReport) -> Value {
    json!({
        "receiver": p.receiver,
        "occluder": p.occluder,
        "expected_case": p.expected_case.as_str(),
        "candidate_case": p.candidate_case,
        "candidate_index": p.candidate_index,
        "case_agrees": p.case_agrees(),
        "judged": p.judged,
        "passed": p.passed(),
        "defects": p.defects.iter().map(defect_json).collect::<Vec<_>>(),
        "notes": p.notes.iter().map(note_json).collect::<Vec<_>>(),
        "penumbra": p.penumbra.as_ref().map(loop_json),
        "umbra": p.umbra.as_ref().map(loop_json),
        "samples": p.samples.as_ref().map(|s| json!({
            "points": s.points, "mismatched": s.mismatched, "fraction": num(s.fraction()),
            "penumbra_differs": s.penumbra_differs, "umbra_differs": s.umbra_differs,
        })),
    })
}

fn opt(v: Option<f64>) -> Value {
    v.map_or(Value::Null, num)
}

impl Report {
    /// The report as JSON (`penumbra-check/1`, docs/oracle.md).
    pub fn to_json(&self) -> Value {
        let t = &self.tolerances;
        let c = self.counts();
        json!({
            "format": FORMAT,
            "passed": self.passed(),
            "internal_error": self.internal_error,
            "tolerances": {
                "area_rel": num(t.area_rel), "area_abs": num(t.area_abs), "dist": num(t.dist),
                "vertex_dist": opt(t.vertex_dist), "sample_fraction": opt(t.sample_fraction),
                "samples": t.samples, "seed": t.seed, "hausdorff_budget": t.hausdorff_budget,
            },
            "summary": {
                "pairs": self.pairs.len(), "passed": c.passed, "failed": c.failed,
                "not_judged": c.not_judged, "missing": c.missing, "extra": c.extra,
            },
            "defects": self.defects.iter().map(defect_json).collect::<Vec<_>>(),
            "notes": self.notes.iter().map(note_json).collect::<Vec<_>>(),
            "pairs": self.pairs.iter().map(pair_json).collect::<Vec<_>>(),
        })
    }

    fn counts(&self) -> Counts {
        let mut c = Counts::default();
        for p in &self.pairs {
            if !p.judged {
                c.not_judged += 1;
            } else if p.passed() {
                c.passed += 1;
            } else {
                c.failed += 1;
            }
            if p.has("missing-pair", None) {
                c.missing += 1;
            }
        }
        c.extra = self
            .defects
            .iter()
            .filter(|d| d.kind() == "extra-pair")
            .count();
        c
    }

    /// A human summary: one line per pair with its figures, then its defects
    /// and notes, and a last line with the verdict.
    pub fn summary(&self) -> String {
        let mut s = String::new();
        if let Some(e) = &self.internal_error {
            let _ = writeln!(s, "internal error: {e}");
        }
        for p in &self.pairs {
            let verdict = if !p.judged {
                "skip"
            } else if p.passed() {
                "ok  "
            } else {
                "FAIL"
            };
            let case = match &p.candidate_case {
                Some(c) if p.case_agrees() => c.clone(),
                Some(c) => format!("{c}, expected {}", p.expected_case.as_str()),
                None => format!("missing, expected {}", p.expected_case.as_str()),
            };
            let _ = writeln!(s, "{verdict} {}/{} ({case})", p.receiver, p.occluder);
            for r in [Region::Penumbra, Region::Umbra] {
                if let Some(l) = p.region(r) {
                    let _ = writeln!(s, "       {:<8} {}", r.as_str(), loop_line(l));
                }
            }
            if let Some(sm) = &p.samples {
                let _ = writeln!(
                    s,
                    "       samples  {} of {} classified differently ({:.3e})",
                    sm.mismatched,
                    sm.points,
                    sm.fraction()
                );
            }
            for d in &p.defects {
                let _ = writeln!(s, "       defect: {d}");
            }
            for n in &p.notes {
                let _ = writeln!(s, "       note: {n}");
            }
        }
        for d in &self.defects {
            let _ = writeln!(s, "defect: {d}");
        }
        for n in &self.notes {
            let _ = writeln!(s, "note: {n}");
        }
        let c = self.counts();
        let _ = write!(
            s,
            "{}: {} pair{}: {} within tolerance, {} not, {} not judged; {} missing, {} extra",
            if self.passed() { "PASS" } else { "FAIL" },
            self.pairs.len(),
            if self.pairs.len() == 1 { "" } else { "s" },
            c.passed,
            c.failed,
            c.not_judged,
            c.missing,
            c.extra
        );
        s
    }
}

#[derive(Default)]
struct Counts {
    passed: usize,
    failed: usize,
    not_judged: usize,
    missing: usize,
    extra: usize,
}

fn loop_line(l: &LoopReport) -> String {
    let rel = l
        .sym_diff_rel
        .as_ref()
        .map_or("inf".to_string(), |r| format!("{:.3e}", r.value));
    let h = match &l.hausdorff {
        None => "inf".to_string(),
        Some(h) if h.distance.is_exact() => format!("{:.3e} exact", h.distance.upper),
        Some(h) => format!("in [{:.3e}, {:.3e}]", h.distance.lower, h.distance.upper),
    };
    let v = l
        .vertex_deviation
        .as_ref()
        .map_or("-".to_string(), |v| format!("{:.3e}", v.worst.value));
    let off = l
        .off_plane
        .as_ref()
        .map_or("-".to_string(), |(m, _)| format!("{:.3e}", m.value));
    let area = match (&l.sym_diff, &l.areas_not_computed) {
        (Some(m), _) => format!("sym-diff {:.3e} (rel {rel})", m.value),
        (None, Some(n)) => match n.slab_edges {
            None => format!("sym-diff not computed ({} crossings)", n.crossings),
            Some(k) => format!("sym-diff not computed ({k} slab edge pieces)"),
        },
        (None, None) => "sym-diff -".to_string(),
    };
    format!("{area}, Hausdorff {h}, vertex dev {v}, off-plane {off}")
}
