//! The shadow output reads back exactly, and the SVG is written.

use penumbra::io::output::{area_squared, shadows_json};
use penumbra::io::scene::parse_shadows;
use penumbra::kernel::Rational;
use penumbra::{scene_shadows, Construction, Scene};

#[test]
fn shadows_round_trip_exactly() {
    let scene = Scene::from_json(penumbra::DEFAULT_SCENE).unwrap();
    let pairs = scene_shadows(&scene, Construction::HullIntersection).unwrap();
    let text = penumbra::io::pretty::to_pretty(&shadows_json(&scene, &pairs, "exact"));
    let doc = parse_shadows(&text).unwrap();
    assert_eq!(doc.pairs.len(), pairs.len());
    for (d, p) in doc.pairs.iter().zip(&pairs) {
        assert_eq!(d.case, p.case.as_str());
        assert_eq!(d.receiver, scene.receivers[p.receiver].name);
        assert_eq!(d.occluder, scene.occluders[p.occluder].name);
        let back: Vec<[Rational; 3]> = p
            .penumbra
            .iter()
            .map(|v| [v.x.clone(), v.y.clone(), v.z.clone()])
            .collect();
        assert_eq!(d.penumbra.vertices, back);
        let back: Vec<[Rational; 3]> = p
            .umbra
            .iter()
            .map(|v| [v.x.clone(), v.y.clone(), v.z.clone()])
            .collect();
        assert_eq!(d.umbra.vertices, back);
        assert_eq!(d.penumbra.area_sq, Some(area_squared(&p.penumbra)));
    }
}

#[test]
fn area_of_the_cube_penumbra_is_exact() {
    // penumbra of the README cube: [-1, 5/4] x [0, 5/4], area 45/16, squared 2025/256
    let text = r#"{"light":{"q1":[0,0,10],"q2":[4,0,10]},"occluders":[{"name":"box",
      "vertices":[[0,0,1],[1,0,1],[1,1,1],[0,1,1],[0,0,2],[1,0,2],[1,1,2],[0,1,2]],
      "faces":[[0,3,2,1],[4,5,6,7],[0,1,5,4],[1,2,6,5],[2,3,7,6],[3,0,4,7]]}],
      "receivers":[{"name":"floor","vertices":[[-10,-10,0],[10,-10,0],[10,10,0],[-10,10,0]]}]}"#;
    let scene = Scene::from_json(text).unwrap();
    let pairs = scene_shadows(&scene, Construction::HullIntersection).unwrap();
    assert_eq!(
        area_squared(&pairs[0].penumbra),
        Rational::new(2025.into(), 256.into())
    );
    let doc = shadows_json(&scene, &pairs, "exact");
    assert_eq!(doc["pairs"][0]["penumbra"]["area"].as_f64(), Some(2.8125));
}

#[test]
fn svg_is_written_with_every_loop() {
    let dir = std::env::temp_dir().join(format!("penumbra-svg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("out.svg");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_penumbra"))
        .args(["shadow", "--svg"])
        .arg(&svg)
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg"));
    // the default scene: one separate pair (penumbra only), one crossing pair (both)
    assert_eq!(text.matches("<title>penumbra of").count(), 2);
    assert_eq!(text.matches("<title>umbra of").count(), 1);
    let _ = std::fs::remove_dir_all(&dir);
}
