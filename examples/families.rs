//! Draws scenes from the named scene families (the generator behind
//! `penumbra gen`, the bench and the property tests) and checks that the
//! independent paths agree on each: the three constructions, the filtered
//! kernel against the exact one, and the loops against the shadow function,
//! the direct classification and the shadow volumes at sample points.
//!
//! ```text
//! cargo run --release --example families [SCENES_PER_FAMILY] [SEED]
//! ```

use penumbra::testing::families::{sample, Family};
use penumbra::testing::verify;
use penumbra::{Construction, Scene};
use std::collections::BTreeMap;

fn main() {
    let mut args = std::env::args().skip(1);
    let count: usize = args.next().map_or(2, |a| a.parse().expect("a count"));
    let seed: u64 = args.next().map_or(1, |a| a.parse().expect("a seed"));
    for &family in Family::ALL {
        let mut cases: BTreeMap<&str, usize> = BTreeMap::new();
        for generated in sample(family, count, seed) {
            let scene = Scene::from_desc(&generated.desc).expect("a generated scene is valid");
            let mut check = || -> Result<(), verify::Disagreement> {
                let pairs = verify::constructions(&scene)?;
                verify::filtered_against(&scene, Construction::HullIntersection, Ok(&pairs))?;
                for pair in &pairs {
                    verify::on_samples(&scene, pair)?;
                    *cases.entry(pair.case.as_str()).or_default() += 1;
                }
                Ok(())
            };
            if let Err(d) = check() {
                panic!("{} ({generated:?}): {d}", family.name());
            }
        }
        println!("{:<24} {cases:?}", family.name());
    }
}
