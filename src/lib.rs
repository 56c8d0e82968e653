//! # penumbra
//!
//! Exact umbra and penumbra loops cast by convex polyhedra under a linear light
//! source (a segment Q1-Q2), by the method of Nishita, Okamura and Nakamae,
//! "Shading models for point and linear sources", ACM Transactions on Graphics
//! 4(2), 1985, as summarised in section 9.6.3 of the survey text the project
//! calls "the seed" (the same text's section 9.6.4 gives the Nishita-Nakamae
//! interreflection method of [`light::radiosity`]).
//!
//! Layers (docs/architecture.md), bottom up:
//!
//! * [`kernel`]: numbers (exact, filtered, plain `f64`), predicates and
//!   constructions;
//! * [`io`]: exact number parsing and the JSON formats (docs/formats.md);
//! * [`model`]: the validated scene and its convex polyhedra and polygons;
//! * [`shadow`]: one module per algorithm (silhouette, projection, hull,
//!   clip, strings, volumes, half-planes, visibility, direct classification)
//!   and the per-pair pipeline;
//! * [`light`] (illuminance, interreflection) and [`render`] (pictures), on
//!   top of the exact visibility;
//! * [`oracle`]: judging another implementation's shadows;
//! * [`testing`]: the named scene families and their proptest strategies.
//!
//! The crate root re-exports the scene model and the pipeline; the
//! algorithms are used by path (`penumbra::shadow::silhouette`).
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

pub mod io;
pub mod kernel;
pub mod light;
pub mod model;
pub mod oracle;
pub mod progress;
pub mod regions;
#[cfg(feature = "render")]
pub mod render;
mod rng;
pub mod shadow;
pub mod testing;

pub use model::{
    convex_hull_3d, validate_receiver, ConvexPolyhedron, Face, HullError, HullFaces, Light,
    Occluder, Optics, PolyhedronError, Receiver, ReceiverError, Scene, SceneProblem, Surface,
};
pub use shadow::{
    occluder_view, pair_shadow, scene_pairs, scene_shadows, scene_shadows_each,
    scene_shadows_mapped, Case, Construction, OccluderView, PairDetail, PairOptions, PairShadow,
    ShadowError,
};

#[doc(hidden)]
pub use shadow::{at_kernel_scale, take_pass_stats};

/// The embedded default scene: a box resting on a floor and a box floating
/// above it, under a tube light.
pub const DEFAULT_SCENE: &str = include_str!("default_scene.json");
