//! The shadows: the per-pair pipeline of Nishita, Okamura and Nakamae (1985,
//! as summarised in section 9.6.3 of the text the project calls "the seed")
//! and its algorithms, one module each, all generic over the number kernel
//! ([`crate::kernel::Scalar`]):
//!
//! * `silhouette`: front, back and edge-on faces and the silhouette loop;
//! * `projection`: the projection regime and the projected contours C_k';
//! * `hull` (Andrew's monotone chain) and `clip` (Sutherland-Hodgman): the
//!   penumbra as conv(C1' u C2'), the umbra as C1' n C2';
//! * `strings`: the seed's P_L/P_R string construction (shares no code with
//!   hull and clip, so the two check each other);
//! * `volumes`: shadow volumes and the penumbra volume as half-spaces;
//! * `halfplanes`: the volumes traced on a receiver plane, for any
//!   configuration (an independent path to the same loops);
//! * `visibility`: the hidden part of the light seen from a point, and the
//!   shadow function of several occluders;
//! * `direct`: classification by the definitions (segments and triangles
//!   against the occluder), sharing nothing with the volumes or loops;
//! * `classify`: many points by both per-point definitions (`direct` and
//!   `visibility`), lit pairs decided on certified probes;
//! * `pipeline`: the cases and the per-pair loops; `two_pass`: all pairs of
//!   a scene, with the filtered kernel's certified first pass.

pub(crate) mod classify;
pub(crate) mod clip;
pub(crate) mod direct;
pub(crate) mod halfplanes;
pub(crate) mod hull;
pub(crate) mod origins;
pub(crate) mod pipeline;
pub(crate) mod projection;
pub(crate) mod silhouette;
pub(crate) mod strings;
pub(crate) mod two_pass;
pub(crate) mod visibility;
pub(crate) mod volumes;

pub use classify::{Classified, Disagreement, PointClassifier};
pub use clip::{clip_half_plane, intersect_canonical, intersect_convex};
pub use direct::{
    classify_direct, classify_direct_given, segment_meets, triangle_meets, PointClass,
    TriangleFilter,
};
pub use halfplanes::{clip_to, trace, HalfPlane, Trace};
pub use hull::convex_hull;
pub use pipeline::{
    at_kernel_scale, lift_canonical, occluder_view, pair_shadow, pencil_centre, scene_shadows,
    scene_shadows_each, scene_shadows_mapped, Case, Construction, OccluderView, PairDetail,
    PairOptions, PairShadow, ShadowError,
};
pub use projection::{project_contour, regime, ProjectedContour, Regime};
pub use silhouette::{classify_faces, silhouette, FaceClass, Silhouette, SilhouetteError};
pub use strings::{string_loops, StringError, StringInput};
pub use two_pass::{scene_pairs, scene_pairs_each, take_pass_stats};
pub use visibility::{
    back_interval, hidden_interval, shadow_function, Hidden, PointVolume, ShadowFunction,
};
pub use volumes::{
    inside_all, point_volume, separating, shadow_volumes, tangency, BoundingPlane, Endpoint,
    PlaneSource, ShadowVolumes, Tangency,
};
