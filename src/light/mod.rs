//! Light: direct illuminance and interreflection on top of the exact
//! visibility of [`crate::shadow`] (binary64 numerics; nothing here decides
//! a predicate, and every value it rounds is a measured quantity, never a
//! decision).
//!
//! * [`illuminance`]: closed-form direct illuminance of a line source over
//!   given visible parameter intervals (Lambertian and isotropic), with
//!   quadrature and Monte-Carlo estimators that check it;
//! * [`quadrature`]: adaptive Gauss-Kronrod; [`config_factors`]: closed-form
//!   configuration factors from the heat-transfer literature;
//! * [`direct_light`]: a scene point's exact shadow function fed to
//!   [`illuminance`];
//! * [`mesh`]: subfaces and corner points with the seed's weights;
//! * [`radiosity`]: the Nishita-Nakamae interreflection method (section 9.6.4
//!   of the seed): Eq. 9.1 form factors, exact shadow functions v_ij,
//!   Gauss-Seidel solve and energy bookkeeping.

//!
//! Everything here but the light's [`Distribution`] (scene data) needs the
//! `light` feature.

mod distribution;
pub use distribution::Distribution;

#[cfg(feature = "light")]
pub mod config_factors;
#[cfg(feature = "light")]
pub mod direct_light;
#[cfg(feature = "light")]
pub mod illuminance;
#[cfg(feature = "light")]
pub mod mesh;
#[cfg(feature = "light")]
pub mod quadrature;
#[cfg(feature = "light")]
pub mod radiosity;

/// Without the `light` feature, only the light's distribution, at the path
/// the scene model uses.
#[cfg(not(feature = "light"))]
pub mod illuminance {
    pub use super::distribution::Distribution;
}
