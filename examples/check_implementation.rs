//! Checks another implementation's shadows against the exact ones, as a test
//! of that implementation would: its loops (here the crate's own plain-`f64`
//! pipeline, standing for the implementation under test) become a candidate
//! document, and the oracle judges it under binary64 tolerances.
//!
//! ```text
//! cargo run --example check_implementation [SCENE.json]
//! ```
//!
//! Exits with a failure when the candidate is not within the tolerances.

use penumbra::oracle::{check, Tolerances};
use penumbra::testing::candidate;
use penumbra::Scene;
use std::process::ExitCode;

fn main() -> ExitCode {
    let text = match std::env::args().nth(1) {
        Some(path) => std::fs::read_to_string(path).expect("a readable scene file"),
        None => penumbra::DEFAULT_SCENE.to_string(),
    };
    let scene = Scene::from_json(&text).expect("a valid scene");
    // An implementation under test would build this document from its own
    // loops: `candidate::shadows_doc` takes any kernel's pairs.
    let Some(doc) = candidate::binary64(&scene) else {
        eprintln!("the binary64 pipeline produced no finite loops");
        return ExitCode::FAILURE;
    };
    let tolerances = Tolerances {
        area_rel: 1e-9,
        dist: 1e-9,
        samples: 200,
        ..Tolerances::default()
    };
    let report = check(&scene, &doc, &tolerances);
    println!("{}", report.summary());
    if report.passed() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
