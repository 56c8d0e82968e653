//! Computes the exact umbra and penumbra loops of a scene and prints them.
//!
//! ```text
//! cargo run --example shadows [SCENE.json]
//! ```
//!
//! Without an argument it uses the embedded default scene. The loops are
//! exact rationals; they are printed rounded to binary64 here.

use penumbra::{scene_shadows, Construction, Scene};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let text = match std::env::args().nth(1) {
        Some(path) => std::fs::read_to_string(path)?,
        None => penumbra::DEFAULT_SCENE.to_string(),
    };
    let scene =
        Scene::from_json(&text).map_err(|problems| format!("invalid scene: {problems:?}"))?;
    for pair in scene_shadows(&scene, Construction::HullIntersection)? {
        println!(
            "{} under {}: {}",
            scene.receivers[pair.receiver].name,
            scene.occluders[pair.occluder].name,
            pair.case.as_str()
        );
        for (what, region) in [("penumbra", &pair.penumbra), ("umbra", &pair.umbra)] {
            let vertices: Vec<String> = region
                .iter()
                .map(|v| {
                    let [x, y, z] = v.to_f64();
                    format!("({x}, {y}, {z})")
                })
                .collect();
            println!("  {what}: {}", vertices.join(" "));
        }
    }
    Ok(())
}
