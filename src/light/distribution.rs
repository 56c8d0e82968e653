//! The light's angular distribution: scene data that the scene model
//! carries (the optional photometric fields of a scene), so it is compiled
//! with or without the `light` feature; the radiometry that uses it is in
//! `illuminance`.

/// The angular distribution of the light emitted by each element of a
/// linear light (`light::illuminance::LineLight`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Distribution {
    /// A diffuse tube: intensity `I sin φ` per unit length, φ the angle between
    /// the ray and the light's axis (Nishita et al. 1985).
    Lambertian,
    /// Each element radiates `I` per unit length uniformly in all directions.
    Isotropic,
}

impl Distribution {
    /// The lower-case name: `"lambertian"` or `"isotropic"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Distribution::Lambertian => "lambertian",
            Distribution::Isotropic => "isotropic",
        }
    }

    /// Parses `"lambertian"` or `"isotropic"` (ASCII case-insensitive,
    /// surrounding whitespace ignored).
    pub fn parse(s: &str) -> Option<Self> {
        let s = s.trim();
        if s.eq_ignore_ascii_case("lambertian") {
            Some(Distribution::Lambertian)
        } else if s.eq_ignore_ascii_case("isotropic") {
            Some(Distribution::Isotropic)
        } else {
            None
        }
    }
}
