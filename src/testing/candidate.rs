//! A candidate for the oracle from another kernel's pairs: what a test of an
//! implementation needs to hand its loops to [`crate::oracle::check`]. The
//! pairs of any kernel become a shadow document (each coordinate taken
//! exactly, as a JSON reader would take its binary64 text); [`binary64`] is
//! the crate's own plain-`f64` pipeline as such a candidate.

use crate::io::scene::{PairDoc, RegionDoc, ShadowsDoc};
use crate::kernel::{Point3, Rational, Scalar};
use crate::{scene_shadows, Construction, PairShadow, Scene};

/// The shadow document of `pairs` computed on `scene`: receiver and occluder
/// names, case labels, reasons and loops. `None` if a coordinate is not a
/// finite number.
pub fn shadows_doc<N: Scalar>(scene: &Scene<N>, pairs: &[PairShadow<N>]) -> Option<ShadowsDoc> {
    let region = |pts: &[Point3<N>]| -> Option<RegionDoc> {
        let vertices = pts
            .iter()
            .map(|p| Some([p.x.to_rational()?, p.y.to_rational()?, p.z.to_rational()?]))
            .collect::<Option<Vec<[Rational; 3]>>>()?;
        Some(RegionDoc {
            vertices,
            area_sq: None,
            bad_coordinate: None,
            bad_area_sq: None,
        })
    };
    let pairs = pairs
        .iter()
        .map(|p| {
            Some(PairDoc {
                receiver: scene.receivers[p.receiver].name.clone(),
                occluder: scene.occluders[p.occluder].name.clone(),
                case: p.case.as_str().to_string(),
                reason: p.reason.clone(),
                penumbra: region(&p.penumbra)?,
                umbra: region(&p.umbra)?,
            })
        })
        .collect::<Option<Vec<_>>>()?;
    Some(ShadowsDoc { pairs })
}

/// The plain binary64 pipeline's loops of `scene` (the hull and intersection
/// construction on `f64`) as a candidate; `None` if it fails or produces a
/// coordinate that is not finite.
pub fn binary64(scene: &Scene<Rational>) -> Option<ShadowsDoc> {
    let sf = scene.convert::<f64>();
    let pairs = scene_shadows(&sf, Construction::HullIntersection).ok()?;
    shadows_doc(&sf, &pairs)
}
