//! Shared checks for the property tests: every invariant of a scene's pairs,
//! and the agreement of the independent paths on sampled points
//! (docs/verification.md).

#![allow(dead_code)]

pub mod hand;
pub mod kernels;

use penumbra::kernel::Rational;
use penumbra::model::{is_canonical_convex, region_contains};
use penumbra::testing::verify;
use penumbra::{Case, Scene};

/// Rational n/d.
pub fn q(n: i64, d: i64) -> Rational {
    Rational::new(n.into(), d.into())
}

/// The case count of a property: `PENUMBRA_PROPTEST_CASES`, else `default`.
pub fn cases(default: u32) -> u32 {
    std::env::var("PENUMBRA_PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// Every invariant of every pair, for all constructions: the constructions
/// agree ([`verify::constructions`]), the loops are canonical and nested as
/// they must be, and the loops agree with the other paths on sample points
/// ([`verify::on_samples`]).
pub fn check_invariants(scene: &Scene<Rational>) {
    let hull = verify::constructions(scene).unwrap_or_else(|d| panic!("{d}"));
    for h in &hull {
        if let Some(hd) = &h.detail {
            assert!(region_contains(&hd.penumbra, &hd.c1.points));
            assert!(region_contains(&hd.penumbra, &hd.c2.points));
            assert!(region_contains(&hd.c1.points, &hd.umbra));
            assert!(region_contains(&hd.c2.points, &hd.umbra));
        }
        assert!(
            is_canonical_convex(&h.penumbra_chart),
            "penumbra not canonical"
        );
        assert!(is_canonical_convex(&h.umbra_chart), "umbra not canonical");
        assert!(
            region_contains(&h.penumbra_chart, &h.umbra_chart),
            "umbra not inside penumbra"
        );
        assert!(
            region_contains(&scene.receivers[h.receiver].polygon, &h.penumbra_chart),
            "penumbra off the receiver"
        );
        if h.case == Case::Point {
            assert_eq!(h.penumbra, h.umbra, "point light: umbra != penumbra");
        }
        verify::on_samples(scene, h).unwrap_or_else(|d| panic!("{d}"));
    }
}
