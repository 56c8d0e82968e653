//! Reading shadows documents (`penumbra-shadows/1`, docs/formats.md): the
//! candidates that the oracle judges, written by this crate's
//! [`super::output`] or by another implementation, which may use plain JSON
//! numbers and even non-finite tokens. The reader walks the JSON with the
//! scene reader's helpers, so its errors name JSON paths the same way.

use super::json::{self, Json, Object};

use super::number::{
    check_range, from_json_number, parse_exact_str_within, quote, NumberError, Rational,
};
use super::scene::{
    as_array, read_json, required, wrong_type, Path, Point, SceneError, SceneErrorKind,
    FORMAT as SCENE_FORMAT, MAX_DOCUMENT_BYTES,
};

/// The value of a shadows document's `format` field.
pub const SHADOWS_FORMAT: &str = "penumbra-shadows/1";

/// What kind of document a text is, as far as its root object tells
/// ([`document_kind`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DocumentKind {
    /// A scene: `format` is `"penumbra-scene/1"`, or there is no `format`
    /// and there is a `light` field.
    Scene,
    /// A shadows document: `format` is `"penumbra-shadows/1"`, or there is
    /// no `format` and there is a `pairs` field.
    Shadows,
}

/// Tells a scene from a shadows document by the root object's `format` (or,
/// without one, by its `light` or `pairs` field); `None` for anything else
/// (not JSON, not an object, another format). Used to explain a document
/// given in the wrong place.
pub fn document_kind(text: &str) -> Option<DocumentKind> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if text.len() > MAX_DOCUMENT_BYTES {
        return None;
    }
    let cleaned = without_non_finite_tokens(text);
    let parsed = json::parse(&cleaned).ok()?;
    let map = parsed.value.as_object()?;
    match map.get("format") {
        Some(Json::String(f)) if f == SCENE_FORMAT => Some(DocumentKind::Scene),
        Some(Json::String(f)) if f == SHADOWS_FORMAT => Some(DocumentKind::Shadows),
        Some(_) => None,
        None if map.contains_key("pairs") => Some(DocumentKind::Shadows),
        None if map.contains_key("light") => Some(DocumentKind::Scene),
        None => None,
    }
}

/// Default longest exact-number string of a shadows document read without a
/// scene ([`parse_shadows`]), in bytes: 2^17. `penumbra check` derives the
/// limit from the exact answer instead ([`ShadowLimits`]).
pub const DEFAULT_SHADOW_NUMBER_LEN: usize = 1 << 17;

/// Limits of the shadows reader.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShadowLimits {
    /// Longest exact-number string read, in bytes. A longer one is a broken
    /// coordinate ([`BadCoordinate`]), refused before any digit is read.
    pub max_number_len: usize,
}

impl Default for ShadowLimits {
    fn default() -> Self {
        ShadowLimits {
            max_number_len: DEFAULT_SHADOW_NUMBER_LEN,
        }
    }
}

/// A coordinate of a candidate region that is a number, but not one that
/// can be judged: not finite (`NaN`, `Infinity`, `-Infinity` as bare tokens
/// or strings, `null`, a fraction over zero, a JSON number beyond binary64),
/// outside the scene range, or longer than the reader's limit.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BadCoordinate {
    /// The vertex (index in `vertices`).
    pub vertex: usize,
    /// The coordinate (0 for x, 1 for y, 2 for z).
    pub axis: usize,
    /// What is wrong, in words.
    pub problem: String,
}

/// One region of a shadow document, as read back.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RegionDoc {
    /// Vertices (exact; plain JSON numbers are allowed and taken as binary64).
    /// Empty when `bad_coordinate` is set.
    pub vertices: Vec<Point>,
    /// `area_sq`, when present and readable.
    pub area_sq: Option<Rational>,
    /// The first broken coordinate of `vertices`, if any: the region cannot
    /// be judged and fails.
    pub bad_coordinate: Option<BadCoordinate>,
    /// Why `area_sq` was present but not read (a broken number), if so.
    pub bad_area_sq: Option<String>,
}

/// One pair of a shadow document, as read back.
#[derive(Debug, Clone, PartialEq)]
pub struct PairDoc {
    /// Receiver name.
    pub receiver: String,
    /// Occluder name.
    pub occluder: String,
    /// Case label (not checked against the known labels here).
    pub case: String,
    /// `reason`, when present.
    pub reason: Option<String>,
    /// Penumbra region.
    pub penumbra: RegionDoc,
    /// Umbra region.
    pub umbra: RegionDoc,
}

/// A shadow document (`penumbra-shadows/1`) as read back. Unknown fields are
/// ignored, as the format requires of readers.
#[derive(Debug, Clone, PartialEq)]
pub struct ShadowsDoc {
    /// The pairs, in document order.
    pub pairs: Vec<PairDoc>,
}

/// Rewrites the bare tokens `NaN`, `Infinity` and `-Infinity` outside JSON
/// strings (what Python's `json.dump` writes for non-finite floats) as the
/// strings `"NaN"`, `"Infinity"` and `"-Infinity"`, so that a candidate
/// holding them is read and its coordinates found broken. No valid JSON text
/// has a capital `N` or `I` outside a string, so valid text is unchanged
/// (borrowed, not copied). Columns of later syntax errors shift by two per
/// rewritten token.
pub fn without_non_finite_tokens(text: &str) -> std::borrow::Cow<'_, str> {
    let bytes = text.as_bytes();
    let mut in_string = false;
    let mut escaped = false;
    let mut out: Option<String> = None;
    let mut copied = 0;
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes[i];
        if in_string {
            if escaped {
                escaped = false;
            } else if b == b'\\' {
                escaped = true;
            } else if b == b'"' {
                in_string = false;
            }
            i += 1;
            continue;
        }
        if b == b'"' {
            in_string = true;
            i += 1;
            continue;
        }
        let token = ["-Infinity", "Infinity", "NaN"]
            .into_iter()
            .find(|t| bytes[i..].starts_with(t.as_bytes()));
        if let Some(t) = token {
            let o = out.get_or_insert_with(|| String::with_capacity(text.len() + 16));
            o.push_str(&text[copied..i]);
            o.push('"');
            o.push_str(t);
            o.push('"');
            i += t.len();
            copied = i;
            continue;
        }
        i += 1;
    }
    match out {
        None => std::borrow::Cow::Borrowed(text),
        Some(mut o) => {
            o.push_str(&text[copied..]);
            std::borrow::Cow::Owned(o)
        }
    }
}

/// Reads one candidate number: `Ok(Ok(q))` a judged value, `Ok(Err(why))` a
/// broken number (a failing candidate), `Err` a value that is not a number
/// at all (unusable input).
fn candidate_number(
    v: &Json<'_>,
    path: &Path<'_>,
    limits: &ShadowLimits,
) -> Result<Result<Rational, String>, SceneError> {
    let q = match v {
        Json::Null => return Ok(Err("null (not a finite number)".into())),
        Json::String(s) if matches!(&**s, "NaN" | "Infinity" | "-Infinity") => {
            return Ok(Err(format!("{s} (not a finite number)")))
        }
        Json::String(s) => parse_exact_str_within(s, limits.max_number_len),
        Json::Number(n) => from_json_number(n),
        _ => return Err(wrong_type(path, "a number or a string", v)),
    };
    let q = match q {
        Ok(q) => q,
        Err(
            e @ (NumberError::Empty
            | NumberError::InvalidSyntax { .. }
            | NumberError::InvalidJsonNumber { .. }),
        ) => return Err(path.error(SceneErrorKind::Coordinate(e))),
        Err(e) => return Ok(Err(e.to_string())),
    };
    Ok(check_range(&q).map(|()| q).map_err(|e| e.to_string()))
}

fn parse_region(
    v: &Json<'_>,
    path: &Path<'_>,
    limits: &ShadowLimits,
) -> Result<RegionDoc, SceneError> {
    let Json::Object(map) = v else {
        return Err(wrong_type(path, "an object", v));
    };
    let vpath = path.field("vertices");
    let items = as_array(required(map, path, "vertices")?, &vpath)?;
    let mut vertices = Vec::with_capacity(items.len());
    let mut bad_coordinate = None;
    for (i, item) in items.iter().enumerate() {
        let ipath = vpath.index(i);
        let coords = as_array(item, &ipath)?;
        if coords.len() != 3 {
            return Err(ipath.error(SceneErrorKind::PointArity { len: coords.len() }));
        }
        let mut point = Vec::with_capacity(3);
        for (axis, c) in coords.iter().enumerate() {
            match candidate_number(c, &ipath.index(axis), limits)? {
                Ok(q) => point.push(q),
                Err(problem) => {
                    if bad_coordinate.is_none() {
                        bad_coordinate = Some(BadCoordinate {
                            vertex: i,
                            axis,
                            problem,
                        });
                    }
                }
            }
        }
        if let Ok(p) = <[Rational; 3]>::try_from(point) {
            vertices.push(p);
        }
    }
    if bad_coordinate.is_some() {
        vertices.clear();
    }
    let (area_sq, bad_area_sq) = match map.get("area_sq") {
        None => (None, None),
        Some(a) => match candidate_number(a, &path.field("area_sq"), limits)? {
            Ok(q) => (Some(q), None),
            // The scene range does not apply to an area; a broken value is
            // only noted.
            Err(why) => (None, Some(why)),
        },
    };
    Ok(RegionDoc {
        vertices,
        area_sq,
        bad_coordinate,
        bad_area_sq,
    })
}

fn string_field(
    map: &Object<'_>,
    path: &Path<'_>,
    field: &'static str,
) -> Result<String, SceneError> {
    match required(map, path, field)? {
        Json::String(s) => Ok(s.to_string()),
        other => Err(wrong_type(&path.field(field), "a string", other)),
    }
}

/// Reads a shadow document (`penumbra-shadows/1`), exactly: vertices given as
/// strings are exact rationals, plain numbers their binary64 values; with
/// the default [`ShadowLimits`].
pub fn parse_shadows(text: &str) -> Result<ShadowsDoc, SceneError> {
    parse_shadows_with(text, &ShadowLimits::default())
}

/// Reads a shadow document with the given limits. Broken coordinates (see
/// [`BadCoordinate`]) are kept in the regions for the oracle to fail; the
/// errors are for documents that are not shadow documents at all.
pub fn parse_shadows_with(text: &str, limits: &ShadowLimits) -> Result<ShadowsDoc, SceneError> {
    let root = Path::Root;
    if text.len() > MAX_DOCUMENT_BYTES {
        return Err(root.error(SceneErrorKind::DocumentTooLarge { size: text.len() }));
    }
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let cleaned = without_non_finite_tokens(text);
    let value = read_json(&cleaned)?;
    let Json::Object(map) = &value else {
        return Err(wrong_type(&root, "an object", &value));
    };
    let scene_error = || {
        root.error(SceneErrorKind::WrongDocument {
            found: "a scene (penumbra-scene/1)",
            expected_kind: "a shadows document",
            expected: SHADOWS_FORMAT,
        })
    };
    match map.get("format") {
        None if !map.contains_key("pairs") && map.contains_key("light") => {
            return Err(scene_error())
        }
        None => {}
        Some(format) => {
            let path = root.field("format");
            match format {
                Json::String(s) if s == SHADOWS_FORMAT => {}
                Json::String(s) if s == SCENE_FORMAT => return Err(scene_error()),
                Json::String(s) => {
                    return Err(path.error(SceneErrorKind::UnsupportedFormat {
                        found: quote(s),
                        expected: SHADOWS_FORMAT,
                    }))
                }
                other => return Err(wrong_type(&path, "a string", other)),
            }
        }
    }
    let pairs_path = root.field("pairs");
    let items = as_array(required(map, &root, "pairs")?, &pairs_path)?;
    let mut pairs = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let path = pairs_path.index(i);
        let Json::Object(m) = item else {
            return Err(wrong_type(&path, "an object", item));
        };
        let reason = match m.get("reason") {
            Some(Json::String(s)) => Some(s.to_string()),
            _ => None,
        };
        pairs.push(PairDoc {
            receiver: string_field(m, &path, "receiver")?,
            occluder: string_field(m, &path, "occluder")?,
            case: string_field(m, &path, "case")?,
            reason,
            penumbra: parse_region(
                required(m, &path, "penumbra")?,
                &path.field("penumbra"),
                limits,
            )?,
            umbra: parse_region(required(m, &path, "umbra")?, &path.field("umbra"), limits)?,
        });
    }
    Ok(ShadowsDoc { pairs })
}
