use super::*;
use num_bigint::BigInt;

const EXAMPLE: &str = r#"{
  "format": "penumbra-scene/1",
  "light": { "q1": [0, 0, 10], "q2": [4, 0, 10] },
  "occluders": [
    { "name": "box",
      "vertices": [[0,0,1],[1,0,1],[1,1,1],[0,1,1],[0,0,2],[1,0,2],[1,1,2],[0,1,2]],
      "faces": [[0,3,2,1],[4,5,6,7],[0,1,5,4],[1,2,6,5],[2,3,7,6],[3,0,4,7]] }
  ],
  "receivers": [
    { "name": "floor", "vertices": [[-10,-10,0],[10,-10,0],[10,10,0],[-10,10,0]] }
  ]
}"#;

fn q(n: i64, d: i64) -> Rational {
    Rational::new(BigInt::from(n), BigInt::from(d))
}

fn int(n: i64) -> Rational {
    q(n, 1)
}

fn pt(x: i64, y: i64, z: i64) -> Point {
    [int(x), int(y), int(z)]
}

/// A minimal valid document with `light`, `occluders` and `receivers`
/// replaced by the given JSON fragments.
fn doc(light: &str, occluders: &str, receivers: &str) -> String {
    format!(r#"{{"light": {light}, "occluders": {occluders}, "receivers": {receivers}}}"#)
}

const LIGHT: &str = r#"{"q1": [0, 0, 10], "q2": [4, 0, 10]}"#;

fn with_occluders(occluders: &str) -> String {
    doc(LIGHT, occluders, "[]")
}

fn with_receivers(receivers: &str) -> String {
    doc(LIGHT, "[]", receivers)
}

/// Parses `text`, expecting an error at `path` whose message contains
/// every string in `words`; returns the error kind.
fn expect_err(text: &str, path: &str, words: &[&str]) -> SceneErrorKind {
    let err = match parse_scene(text) {
        Ok(scene) => panic!("expected an error at {path}, parsed {scene:?}"),
        Err(e) => e,
    };
    assert_eq!(err.path, path, "{err}");
    let msg = err.to_string();
    assert!(msg.starts_with(&format!("{path}: ")), "{msg}");
    for w in words {
        assert!(msg.contains(w), "{msg:?} should mention {w:?}");
    }
    err.kind
}

fn example_scene() -> SceneDesc {
    SceneDesc {
        light: LightDesc {
            q1: pt(0, 0, 10),
            q2: pt(4, 0, 10),
        },
        occluders: vec![OccluderDesc {
            name: "box".to_owned(),
            ..crate::testing::families::cuboid(pt(0, 0, 1), pt(1, 1, 2))
        }],
        receivers: vec![ReceiverDesc {
            plane_through: None,
            name: "floor".to_owned(),
            vertices: vec![
                pt(-10, -10, 0),
                pt(10, -10, 0),
                pt(10, 10, 0),
                pt(-10, 10, 0),
            ],
        }],
        optics: Default::default(),
    }
}

#[test]
fn parses_example_scene() {
    assert_eq!(parse_scene(EXAMPLE), Ok(example_scene()));
}

#[test]
fn format_is_optional_and_lists_may_be_empty() {
    let scene = parse_scene(&doc(LIGHT, "[]", "[]")).unwrap();
    assert!(scene.occluders.is_empty() && scene.receivers.is_empty());
    assert_eq!(scene.light.q2, pt(4, 0, 10));
}

#[test]
fn string_coordinates_are_exact() {
    let scene = parse_scene(&doc(
        r#"{"q1": ["0.1", "1/3", "-2.5e-3"], "q2": ["-7/22", "1E5", "12"]}"#,
        "[]",
        "[]",
    ))
    .unwrap();
    assert_eq!(scene.light.q1, [q(1, 10), q(1, 3), q(-1, 400)]);
    assert_eq!(scene.light.q2, [q(-7, 22), int(100_000), int(12)]);
}

#[test]
fn number_coordinates_are_binary64_values() {
    let scene = parse_scene(&doc(
        r#"{"q1": [0.1, -0, 1e-150], "q2": [123456789012345678901234567890, 2.5, -1]}"#,
        "[]",
        "[]",
    ))
    .unwrap();
    let tenth = Rational::new(
        BigInt::from(3_602_879_701_896_397_i64),
        BigInt::from(36_028_797_018_963_968_i64),
    );
    assert_eq!(scene.light.q1[0], tenth);
    assert_ne!(scene.light.q1[0], q(1, 10));
    assert_eq!(scene.light.q1[1], int(0));
    assert_eq!(
        Some(scene.light.q1[2].clone()),
        Rational::from_float(1e-150)
    );
    assert_eq!(
        Some(scene.light.q2[0].clone()),
        Rational::from_float(123_456_789_012_345_678_901_234_567_890.0)
    );
    assert_eq!(scene.light.q2[1], q(5, 2));
}

#[test]
fn round_trip() {
    let mut scene = example_scene();
    scene.light.q1 = [q(1, 10), q(-1, 3), Rational::from_float(0.1).unwrap()];
    scene.occluders.push(OccluderDesc {
        hull: false,
        name: "tiny \"quoted\" ünïcode".to_owned(),
        vertices: vec![[
            Rational::from_float(1e-150).unwrap(),
            q(-123_456_789, 1024),
            Rational::new(BigInt::from(1) << 500usize, BigInt::from(3)),
        ]],
        faces: vec![vec![], vec![0, 4_294_967_295]],
    });
    scene.receivers.push(ReceiverDesc {
        plane_through: None,
        name: "box".to_owned(),
        vertices: vec![],
    });
    let text = scene.to_json().to_string();
    assert_eq!(parse_scene(&text), Ok(scene.clone()));
    let pretty = serde_json::to_string_pretty(&scene.to_json()).unwrap();
    assert_eq!(parse_scene(&pretty), Ok(scene.clone()));
    // The example document round-trips too.
    let parsed = parse_scene(EXAMPLE).unwrap();
    assert_eq!(parse_scene(&parsed.to_json().to_string()), Ok(parsed));
    // Coordinates are written as exact strings.
    let json = scene.to_json();
    assert_eq!(json["format"], FORMAT);
    assert_eq!(json["light"]["q1"][1], "-1/3");
    assert_eq!(json["light"]["q2"][0], "4");
    assert_eq!(json["occluders"][0]["faces"][0][1], 3);
}

#[test]
fn syntax_errors_have_line_and_column() {
    let kind = expect_err("{\n  \"light\": [1,,2]\n}", "$", &["line 2", "column"]);
    assert!(matches!(kind, SceneErrorKind::Syntax { line: 2, .. }));
    let kind = expect_err("", "$", &["invalid JSON"]);
    assert!(matches!(kind, SceneErrorKind::Syntax { .. }));
    expect_err(&format!("{EXAMPLE} x"), "$", &["invalid JSON", "trailing"]);
}

#[test]
fn document_size_is_limited() {
    let big = " ".repeat(MAX_DOCUMENT_BYTES + 1);
    let kind = expect_err(&big, "$", &["64 MiB"]);
    assert_eq!(
        kind,
        SceneErrorKind::DocumentTooLarge {
            size: MAX_DOCUMENT_BYTES + 1
        }
    );
}

#[test]
fn wrong_types_are_reported_with_paths() {
    let kind = expect_err("[]", "$", &["expected an object", "found an array"]);
    assert_eq!(
        kind,
        SceneErrorKind::WrongType {
            expected: "an object",
            found: "an array"
        }
    );
    expect_err(&doc("5", "[]", "[]"), "light", &["an object", "a number"]);
    expect_err(&doc(LIGHT, "{}", "[]"), "occluders", &["an array"]);
    expect_err(
        &doc(LIGHT, "[]", "null"),
        "receivers",
        &["an array", "null"],
    );
    expect_err(
        &doc(r#"{"q1": "0,0,0", "q2": [0,0,0]}"#, "[]", "[]"),
        "light.q1",
        &["an array", "a string"],
    );
    expect_err(
        &doc(r#"{"q1": [0,0,0], "q2": [0,true,0]}"#, "[]", "[]"),
        "light.q2[1]",
        &["a number or a string", "a boolean"],
    );
    expect_err(&with_occluders("[3]"), "occluders[0]", &["an object"]);
    expect_err(
        &with_occluders(r#"[{"name": 1, "vertices": [], "faces": []}]"#),
        "occluders[0].name",
        &["a string", "a number"],
    );
    expect_err(
        &with_occluders(r#"[{"name": "a", "vertices": [], "faces": [1]}]"#),
        "occluders[0].faces[0]",
        &["an array"],
    );
    expect_err(
        &with_occluders(r#"[{"name": "a", "vertices": [], "faces": [[0, "1"]]}]"#),
        "occluders[0].faces[0][1]",
        &["a non-negative integer", "a string"],
    );
    expect_err(
        &with_receivers(r#"[{"name": "a", "vertices": [[0,0,0], {}]}]"#),
        "receivers[0].vertices[1]",
        &["an array", "an object"],
    );
    expect_err(
        &format!(r#"{{"format": 1, "light": {LIGHT}, "occluders": [], "receivers": []}}"#),
        "format",
        &["a string"],
    );
}

#[test]
fn missing_fields_are_reported() {
    let kind = expect_err(
        r#"{"light": {"q1": [0,0,0], "q2": [0,0,1]}, "receivers": []}"#,
        "$",
        &["missing", "\"occluders\""],
    );
    assert_eq!(kind, SceneErrorKind::MissingField { field: "occluders" });
    expect_err(r#"{"occluders": [], "receivers": []}"#, "$", &["\"light\""]);
    expect_err(
        r#"{"light": {"q1": [0,0,0], "q2": [0,0,1]}, "occluders": []}"#,
        "$",
        &["\"receivers\""],
    );
    expect_err(
        &doc(r#"{"q1": [0,0,0]}"#, "[]", "[]"),
        "light",
        &["missing", "\"q2\""],
    );
    expect_err(
        &with_occluders(r#"[{"name": "a", "vertices": []}]"#),
        "occluders[0]",
        &["\"faces\""],
    );
    expect_err(
        &with_occluders(r#"[{"vertices": [], "faces": []}]"#),
        "occluders[0]",
        &["\"name\""],
    );
    expect_err(
        &with_receivers(r#"[{"name": "a"}]"#),
        "receivers[0]",
        &["\"vertices\""],
    );
}

#[test]
fn unknown_fields_are_reported_with_allowed_ones() {
    let kind = expect_err(
        &EXAMPLE.replace("\"light\"", "\"lihgt\""),
        "$",
        &[
            "unknown field \"lihgt\"",
            "format, light, occluders, receivers",
        ],
    );
    assert!(matches!(kind, SceneErrorKind::UnknownField { .. }));
    expect_err(
        &doc(
            r#"{"q1": [0,0,0], "q2": [0,0,1], "q3": [1,1,1]}"#,
            "[]",
            "[]",
        ),
        "light",
        &["\"q3\"", "q1, q2"],
    );
    expect_err(
        &EXAMPLE.replace("\"faces\"", "\"faces\": [], \"face\""),
        "occluders[0]",
        &["\"face\"", "name, vertices, faces"],
    );
    expect_err(
        &with_receivers(r#"[{"name": "a", "vertices": [], "faces": []}]"#),
        "receivers[0]",
        &["\"faces\"", "name, vertices"],
    );
}

#[test]
fn format_must_match() {
    let kind = expect_err(
        &EXAMPLE.replace("penumbra-scene/1", "penumbra-scene/2"),
        "format",
        &["unsupported format", "penumbra-scene/2"],
    );
    assert!(matches!(kind, SceneErrorKind::UnsupportedFormat { .. }));
}

#[test]
fn points_need_three_coordinates() {
    let kind = expect_err(
        &EXAMPLE.replace("[1,1,2]", "[1,1]"),
        "occluders[0].vertices[6]",
        &["exactly 3 coordinates", "found 2"],
    );
    assert_eq!(kind, SceneErrorKind::PointArity { len: 2 });
    expect_err(
        &doc(r#"{"q1": [0,0,0,0], "q2": [0,0,1]}"#, "[]", "[]"),
        "light.q1",
        &["found 4"],
    );
    expect_err(
        &with_receivers(r#"[{"name": "a", "vertices": [[]]}]"#),
        "receivers[0].vertices[0]",
        &["found 0"],
    );
}

#[test]
fn bad_coordinates_are_reported() {
    let kind = expect_err(
        &EXAMPLE.replace("[0,1,2]", "[0,1,\"abc\"]"),
        "occluders[0].vertices[7][2]",
        &["invalid coordinate", "\"abc\""],
    );
    assert!(matches!(
        kind,
        SceneErrorKind::Coordinate(NumberError::InvalidSyntax { .. })
    ));
    expect_err(
        &doc(r#"{"q1": [0,0,0], "q2": [0,"1/0",0]}"#, "[]", "[]"),
        "light.q2[1]",
        &["denominator is zero"],
    );
    expect_err(
        &doc(r#"{"q1": [0,0,0], "q2": [0,0,1e400]}"#, "[]", "[]"),
        "light.q2[2]",
        &["1e400", "binary64"],
    );
    expect_err(
        &doc(r#"{"q1": ["1e99999",0,0], "q2": [0,0,1]}"#, "[]", "[]"),
        "light.q1[0]",
        &["exponent"],
    );
    let long = "1".repeat(2000);
    expect_err(
        &doc(
            &format!(r#"{{"q1": [0,0,0], "q2": [0,0,"{long}"]}}"#),
            "[]",
            "[]",
        ),
        "light.q2[2]",
        &["at most 1000 bytes"],
    );
    // Range: 1e200 is a valid binary64 value but above 2^512.
    let kind = expect_err(
        &with_receivers(r#"[{"name": "a", "vertices": [[0, 1e200, 0]]}]"#),
        "receivers[0].vertices[0][1]",
        &["too large", "2^512"],
    );
    assert!(matches!(
        kind,
        SceneErrorKind::Coordinate(NumberError::TooLarge { .. })
    ));
    expect_err(
        &with_receivers(r#"[{"name": "a", "vertices": [[0, 0, "-1e-200"]]}]"#),
        "receivers[0].vertices[0][2]",
        &["too small", "2^-512"],
    );
}

#[test]
fn face_indices_must_be_plain_non_negative_integers() {
    let face = |f: &str| {
        with_occluders(&format!(
            r#"[{{"name": "a", "vertices": [], "faces": [[0, {f}]]}}]"#
        ))
    };
    let kind = expect_err(&face("-1"), "occluders[0].faces[0][1]", &["-1", "negative"]);
    assert!(matches!(kind, SceneErrorKind::NegativeIndex { .. }));
    expect_err(&face("-0"), "occluders[0].faces[0][1]", &["negative"]);
    for bad in ["1.0", "1e2", "1E0", "2.5"] {
        let kind = expect_err(
            &face(bad),
            "occluders[0].faces[0][1]",
            &["not an integer literal"],
        );
        assert!(matches!(kind, SceneErrorKind::IndexNotInteger { .. }));
    }
    for big in ["4294967296", "99999999999999999999999999"] {
        let kind = expect_err(&face(big), "occluders[0].faces[0][1]", &[big, "too large"]);
        assert!(matches!(kind, SceneErrorKind::IndexTooLarge { .. }));
    }
    let scene = parse_scene(&face("4294967295")).unwrap();
    assert_eq!(scene.occluders[0].faces, vec![vec![0, 4_294_967_295]]);
}

#[test]
fn names_must_be_non_empty_and_unique() {
    let kind = expect_err(
        &with_receivers(r#"[{"name": "", "vertices": []}]"#),
        "receivers[0].name",
        &["empty"],
    );
    assert_eq!(kind, SceneErrorKind::EmptyName);
    let kind = expect_err(
        &with_occluders(
            r#"[{"name": "a", "vertices": [], "faces": []},
                {"name": "b", "vertices": [], "faces": []},
                {"name": "a", "vertices": [], "faces": []}]"#,
        ),
        "occluders[2].name",
        &["duplicate name \"a\"", "occluders[0]"],
    );
    assert_eq!(
        kind,
        SceneErrorKind::DuplicateName {
            name: "a".to_owned(),
            first: "occluders[0]".to_owned()
        }
    );
    expect_err(
        &with_receivers(r#"[{"name": "f", "vertices": []}, {"name": "f", "vertices": []}]"#),
        "receivers[1].name",
        &["duplicate", "receivers[0]"],
    );
    // An occluder and a receiver may share a name.
    let scene = parse_scene(&doc(
        LIGHT,
        r#"[{"name": "x", "vertices": [], "faces": []}]"#,
        r#"[{"name": "x", "vertices": []}]"#,
    ))
    .unwrap();
    assert_eq!(scene.occluders[0].name, scene.receivers[0].name);
}

#[test]
fn long_texts_are_truncated_in_messages() {
    let name = "n".repeat(500);
    let err = parse_scene(&with_receivers(&format!(
        r#"[{{"name": "{name}", "vertices": []}}, {{"name": "{name}", "vertices": []}}]"#
    )))
    .unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("...") && msg.len() < 200, "{msg}");
    let err = parse_scene(&format!(r#"{{"{name}": 1}}"#)).unwrap_err();
    assert!(err.to_string().len() < 200, "{err}");
}
