//! JSON reports of the `volumes` and `classify` commands (docs/formats.md).

use super::number::to_exact_string;
use crate::kernel::{Point3, Rational, Scalar};
use crate::shadow::direct::PointClass;
use crate::shadow::visibility::{Hidden, ShadowFunction};
use crate::shadow::volumes::{BoundingPlane, PlaneSource, Tangency};
use serde_json::{json, Value};

/// Format tag of `penumbra volumes`.
pub const VOLUMES_FORMAT: &str = "penumbra-volumes/1";
/// Format tag of `penumbra classify`.
pub const CLASSIFY_FORMAT: &str = "penumbra-classification/1";

fn exact<N: Scalar>(v: &N) -> Value {
    match v.to_rational() {
        Some(q) => json!(to_exact_string(&q)),
        None => Value::Null,
    }
}

/// A point as exact strings.
pub fn point_json<N: Scalar>(p: &Point3<N>) -> Value {
    json!([exact(&p.x), exact(&p.y), exact(&p.z)])
}

/// A tagged plane: `normal . p <= offset` holds inside.
pub fn plane_json<N: Scalar>(bp: &BoundingPlane<N>) -> Value {
    let source = match bp.source {
        PlaneSource::SilhouetteEdge { endpoint, a, b } => json!({
            "kind": "silhouette-edge",
            "endpoint": endpoint.map(|e| e.as_str()).unwrap_or("viewpoint"),
            "edge": [a, b],
        }),
        PlaneSource::FrontFace { face } => json!({ "kind": "front-face", "face": face }),
        PlaneSource::Bridge { vertex } => json!({ "kind": "bridge", "vertex": vertex }),
    };
    json!({
        "normal": point_json(&bp.plane.normal),
        "offset": exact(&bp.plane.offset),
        "source": source,
    })
}

/// Planes as a JSON list.
pub fn planes_json<'a, N: Scalar + 'a>(
    planes: impl IntoIterator<Item = &'a BoundingPlane<N>>,
) -> Value {
    Value::Array(planes.into_iter().map(plane_json).collect())
}

/// The tangency (P_L, P_R) of an occluder, or null.
pub fn tangency_json(t: Option<&Tangency>) -> Value {
    match t {
        None => Value::Null,
        Some(t) => json!({ "left": t.left, "right": t.right }),
    }
}

fn interval_json<N: Scalar>(a: &N, b: &N) -> Value {
    json!([exact(a), exact(b)])
}

/// One classified point.
pub fn classified_point_json(
    p: &Point3<Rational>,
    receiver: Option<&str>,
    names: &[String],
    direct: &[PointClass],
    sf: &ShadowFunction<Rational>,
) -> Value {
    let occ: Vec<Value> = names
        .iter()
        .zip(direct)
        .zip(&sf.per_occluder)
        .map(|((name, class), hidden)| {
            json!({
                "name": name,
                "class": class.as_str(),
                "hidden": match hidden {
                    Hidden::Nothing => Value::Null,
                    Hidden::Interval(a, b) => interval_json(a, b),
                },
            })
        })
        .collect();
    json!({
        "point": point_json(p),
        "receiver": receiver,
        "class": sf.class().as_str(),
        "visible_fraction": exact(&sf.visible_fraction),
        "visible_fraction_f64": sf.visible_fraction.to_f64(),
        "hidden": sf.hidden.iter().map(|(a, b)| interval_json(a, b)).collect::<Vec<_>>(),
        "visible": sf.visible.iter().map(|(a, b)| interval_json(a, b)).collect::<Vec<_>>(),
        "occluders": occ,
    })
}
