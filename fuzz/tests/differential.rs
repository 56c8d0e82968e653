//! The differential template can pass and can fail: the exact pipeline as
//! the implementation passes on every seed input of `small_polyhedra` (the
//! same input type), and an implementation that writes its penumbrae
//! clockwise fails on the first input with a penumbra.

use penumbra::io::scene::ShadowsDoc;
use penumbra::kernel::Rational;
use penumbra::testing::candidate::shadows_doc;
use penumbra::{scene_shadows, Construction, PairOptions, Scene};
use penumbra_fuzz::{check_differential, Implementation, SmallScene};
use std::path::Path;

struct Exact {
    clockwise: bool,
}

impl Implementation for Exact {
    fn shadows(&self, scene: &Scene<Rational>) -> Option<ShadowsDoc> {
        let mut pairs =
            scene_shadows(scene, PairOptions::loops(Construction::HullIntersection)).ok()?;
        if self.clockwise {
            for p in &mut pairs {
                p.penumbra.reverse();
            }
        }
        shadows_doc(scene, &pairs)
    }
}

fn seeds() -> Vec<SmallScene> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("corpus/small_polyhedra");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("the small_polyhedra seed corpus")
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    files
        .iter()
        .filter_map(|f| {
            let data = std::fs::read(f).unwrap();
            arbitrary::Arbitrary::arbitrary_take_rest(arbitrary::Unstructured::new(&data)).ok()
        })
        .collect()
}

#[test]
fn the_exact_pipeline_passes() {
    let seeds = seeds();
    assert!(!seeds.is_empty());
    for s in &seeds {
        check_differential(&Exact { clockwise: false }, s);
    }
}

#[test]
fn clockwise_penumbrae_fail() {
    let failed = seeds().iter().any(|s| {
        std::panic::catch_unwind(|| check_differential(&Exact { clockwise: true }, s)).is_err()
    });
    assert!(failed, "some seed has a penumbra of three or more vertices");
}
