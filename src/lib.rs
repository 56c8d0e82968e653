//! # penumbra
//!
//! Exact umbra and penumbra loops cast by convex polyhedra under a linear light
//! source (a segment Q1-Q2), by the method of Nishita, Okamura and Nakamae,
//! "Shading models for point and linear sources", ACM Transactions on Graphics
//! 4(2), 1985, as summarised in the seed text (section 9.6.3).
//!
//! Layers (docs/architecture.md): [`kernel`] (numbers, predicates,
//! constructions) at the bottom; the models ([`ConvexPolyhedron`], [`Scene`]);
//! one module per algorithm (silhouette, projection, hull, clip, strings,
//! volumes); the pipeline ([`scene_shadows`]); and [`io`] for the formats.
//!
//! ```
//! use penumbra::{scene_shadows, Case, Construction, Scene};
//! let scene = Scene::from_json(penumbra::DEFAULT_SCENE).unwrap();
//! let pairs = scene_shadows(&scene, Construction::HullIntersection).unwrap();
//! assert_eq!(pairs.len(), 2);
//! assert!(pairs.iter().all(|p| p.case != Case::Unsupported));
//! ```

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod kernel;

mod clip;
pub mod config_factors;
mod direct;
pub mod direct_light;
mod halfplanes;
mod hull;
mod hull3d;
pub mod illuminance;
pub mod io;
pub mod mesh;
pub mod oracle;
pub mod picture;
mod polygon;
mod polyhedron;
pub mod progress;
mod projection;
pub mod quadrature;
pub mod radiosity;
pub mod render;
mod scene;
mod shadow;
mod silhouette;
#[cfg(feature = "proptest")]
pub mod strategies;
mod strings;
mod two_pass;
mod visibility;
mod volumes;

pub use clip::{clip_half_plane, intersect_canonical, intersect_convex};
pub use direct::{classify_direct, segment_meets, triangle_meets, PointClass};
pub use halfplanes::{clip_to, trace, HalfPlane, Trace};
pub use hull::convex_hull;
pub use hull3d::{convex_hull_3d, HullError, HullFaces};
pub use polygon::{
    contains, is_canonical_convex, region_contains, simplify_convex, twice_signed_area,
};
pub use polyhedron::{ConvexPolyhedron, Face, PolyhedronError};
pub use projection::{project_contour, regime, ProjectedContour, Regime};
pub use scene::{
    validate_receiver, Light, Occluder, Optics, Receiver, ReceiverError, Scene, SceneProblem,
    Surface,
};
pub use shadow::{
    at_kernel_scale, lift_canonical, occluder_view, pair_shadow, pencil_centre, scene_shadows,
    Case, Construction, OccluderView, PairDetail, PairOptions, PairShadow, ShadowError,
};
pub use silhouette::{classify_faces, silhouette, FaceClass, Silhouette, SilhouetteError};
pub use strings::{string_loops, StringError, StringInput};
pub use two_pass::{scene_pairs, take_pass_stats};
pub use visibility::{
    back_interval, hidden_interval, shadow_function, Hidden, PointVolume, ShadowFunction,
};
pub use volumes::{
    inside_all, penumbra_planes, point_volume, separating, shadow_volumes, tangency, BoundingPlane,
    Endpoint, PlaneSource, ShadowVolumes, Tangency,
};

/// The embedded default scene: a box resting on a floor and a box floating
/// above it, under a tube light.
pub const DEFAULT_SCENE: &str = include_str!("default_scene.json");
