//! Reading and writing scene descriptions in the `penumbra-scene/1` format.
//!
//! A scene is a JSON document:
//!
//! ```json
//! {
//!   "format": "penumbra-scene/1",
//!   "light": { "q1": [0, 0, 10], "q2": [4, 0, 10] },
//!   "occluders": [
//!     { "name": "box",
//!       "vertices": [[0,0,1],[1,0,1],[1,1,1],[0,1,1],[0,0,2],[1,0,2],[1,1,2],[0,1,2]],
//!       "faces": [[0,3,2,1],[4,5,6,7],[0,1,5,4],[1,2,6,5],[2,3,7,6],[3,0,4,7]] }
//!   ],
//!   "receivers": [
//!     { "name": "floor", "vertices": [[-10,-10,0],[10,-10,0],[10,10,0],[-10,10,0]] }
//!   ]
//! }
//! ```
//!
//! - `format` is optional; if present it must be `"penumbra-scene/1"`.
//! - `light` (a segment light source from `q1` to `q2`), `occluders` and
//!   `receivers` are required; the two lists may be empty.
//! - A point is an array of exactly three coordinates. A coordinate is a JSON
//!   number, meaning the binary64 value nearest to it (see
//!   [`from_json_number`]), or a string holding an exact rational such as
//!   `"0.1"` or `"1/3"` (see [`parse_exact_str`]). Every coordinate must pass
//!   [`check_range`].
//! - Face indices are non-negative JSON integers written without fraction or
//!   exponent, at most `u32::MAX`.
//! - Names are non-empty strings, unique among the occluders and unique among
//!   the receivers.
//! - Unknown fields are errors.
//!
//! Only the structure, the numbers and the names are checked here; the
//! geometry (index ranges, planarity, convexity, ...) is validated elsewhere.
//! Every error names the JSON path of the offending value, such as
//! `occluders[0].vertices[3][2]`.
//!
//! The reader of shadows documents (`penumbra-shadows/1`, the candidates
//! the oracle judges) shares this JSON walker; it lives in
//! [`super::shadows`] and is re-exported here under its former paths.

use std::collections::HashMap;
use std::fmt;

use serde_json::{Map, Value};

use super::json::{self, Json, Object};

use super::number::{
    check_range, from_json_number, parse_exact_str, quote, to_exact_string, NumberError, Rational,
};
pub use super::shadows::{
    document_kind, parse_shadows, parse_shadows_with, without_non_finite_tokens, BadCoordinate,
    DocumentKind, PairDoc, RegionDoc, ShadowLimits, ShadowsDoc, DEFAULT_SHADOW_NUMBER_LEN,
    SHADOWS_FORMAT,
};

/// The value of the `format` field.
pub const FORMAT: &str = "penumbra-scene/1";

/// Largest accepted document, in bytes (64 MiB).
pub const MAX_DOCUMENT_BYTES: usize = 64 * 1024 * 1024;

/// A point in space with exact coordinates `[x, y, z]`.
pub type Point = [Rational; 3];

/// A whole scene: one segment light, the occluders and the receivers.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneDesc {
    /// The light source.
    pub light: LightDesc,
    /// The objects that cast shadows.
    pub occluders: Vec<OccluderDesc>,
    /// The surfaces on which shadows are computed.
    pub receivers: Vec<ReceiverDesc>,
    /// The optional photometric fields and the camera (all absent by default).
    pub optics: OpticsDesc,
}

/// The optional fields used for illuminance, interreflection and pictures.
///
/// Every field is optional in the JSON and `None` (or missing) here when
/// absent, so a scene written back keeps exactly the fields it was given.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct OpticsDesc {
    /// `light.intensity`: intensity per unit length of the tube (>= 0).
    pub intensity: Option<Rational>,
    /// `light.distribution`: `"lambertian"` or `"isotropic"`.
    pub distribution: Option<String>,
    /// Per occluder (same order as [`SceneDesc::occluders`]; a missing entry
    /// means no optional fields, and [`parse_scene`] leaves out trailing
    /// entries without fields): `reflectance` and `emission`.
    pub occluders: Vec<SurfaceDesc>,
    /// Per receiver (same order as [`SceneDesc::receivers`]).
    pub receivers: Vec<SurfaceDesc>,
    /// The root `camera` field.
    pub camera: Option<CameraDesc>,
}

/// The optional `reflectance` and `emission` of an occluder or a receiver.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SurfaceDesc {
    /// Diffuse reflectance in [0, 1].
    pub reflectance: Option<PerFace>,
    /// Emitted radiant exitance (>= 0), for self-luminous faces.
    pub emission: Option<PerFace>,
}

/// A value for every face at once, or one value per face (occluders only).
#[derive(Debug, Clone, PartialEq)]
pub enum PerFace {
    /// The same value on every face.
    All(Rational),
    /// One value per face, in face order.
    Each(Vec<Rational>),
}

/// The root `camera` field: a perspective camera for `penumbra render`.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraDesc {
    /// The eye point.
    pub eye: Point,
    /// The point looked at.
    pub target: Point,
    /// The up direction (default `[0, 0, 1]`).
    pub up: Option<Point>,
    /// Vertical field of view in degrees, in (0, 180) (default 45).
    pub fov: Option<Rational>,
    /// Image width in pixels, 1..=8192 (default 640).
    pub width: Option<u32>,
    /// Image height in pixels, 1..=8192 (default 480).
    pub height: Option<u32>,
}

/// A segment light source between two points.
#[derive(Debug, Clone, PartialEq)]
pub struct LightDesc {
    /// First end point of the light segment.
    pub q1: Point,
    /// Second end point of the light segment.
    pub q2: Point,
}

/// An occluding polyhedron given by its vertices and faces.
#[derive(Debug, Clone, PartialEq)]
pub struct OccluderDesc {
    /// The occluder's name, unique among the occluders.
    pub name: String,
    /// The vertices.
    pub vertices: Vec<Point>,
    /// The faces, each a list of indices into `vertices` (not checked here).
    /// Empty for a hull occluder.
    pub faces: Vec<Vec<usize>>,
    /// Given as `"hull"`: the occluder is the exact convex hull of
    /// `vertices` (faces found by the hull builder, coplanar points merged
    /// into one face), and `faces` is empty.
    pub hull: bool,
}

/// A receiving polygon given by its vertices.
#[derive(Debug, Clone, PartialEq)]
pub struct ReceiverDesc {
    /// The receiver's name, unique among the receivers.
    pub name: String,
    /// The vertices of the polygon, in order.
    pub vertices: Vec<Point>,
    /// Given as `"plane_through": [i, j, k]`: the receiver's plane is the
    /// plane through these three vertices, and every other vertex is taken
    /// at its exact orthogonal projection onto it (for vertices computed in
    /// floating point, which are rarely exactly coplanar).
    pub plane_through: Option<[usize; 3]>,
}

/// An error in a scene document, with the JSON path of the offending value.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{path}: {kind}")]
pub struct SceneError {
    /// The JSON path of the offending value, like `occluders[0].vertices[3][2]`,
    /// or `$` for the whole document.
    pub path: String,
    /// What is wrong there.
    pub kind: SceneErrorKind,
}

/// What is wrong in a scene document.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SceneErrorKind {
    /// The document is larger than [`MAX_DOCUMENT_BYTES`].
    #[error("the document is {size} bytes long; at most 64 MiB (67108864 bytes) are allowed")]
    DocumentTooLarge {
        /// The document's size in bytes.
        size: usize,
    },
    /// The document is not valid JSON.
    #[error("invalid JSON at line {line} column {column}: {message}")]
    Syntax {
        /// The line of the error (1-based).
        line: usize,
        /// The column of the error (1-based).
        column: usize,
        /// serde_json's description of the error.
        message: String,
    },
    /// A value has the wrong JSON type.
    #[error("expected {expected}, found {found}")]
    WrongType {
        /// What was expected.
        expected: &'static str,
        /// The JSON type found.
        found: &'static str,
    },
    /// A receiver's `plane_through` is not three vertex indices.
    #[error("plane_through must list three vertex indices")]
    PlaneThroughNotThree,
    /// An occluder has both `hull` and `vertices` or `faces`.
    #[error("an occluder is given either by \"hull\" (points) or by \"vertices\" and \"faces\", not both")]
    HullWithMesh,
    /// A required field is missing.
    #[error("missing required field \"{field}\"")]
    MissingField {
        /// The missing field.
        field: &'static str,
    },
    /// An object has a field that the format does not define.
    #[error("unknown field \"{field}\"; allowed fields are: {}", .allowed.join(", "))]
    UnknownField {
        /// The unknown field's name.
        field: String,
        /// The fields allowed in this object.
        allowed: &'static [&'static str],
    },
    /// The `format` field is not the one expected (`"penumbra-scene/1"` in
    /// a scene, `"penumbra-shadows/1"` in a shadows document).
    #[error("unsupported format \"{found}\"; expected \"{expected}\"")]
    UnsupportedFormat {
        /// The (possibly truncated) format found.
        found: String,
        /// The format expected here.
        expected: &'static str,
    },
    /// The document is of another known kind than the one expected (a scene
    /// where a shadows document was expected, or the reverse).
    #[error("expected {expected_kind} (\"{expected}\"), found {found}")]
    WrongDocument {
        /// What the document is, in words.
        found: &'static str,
        /// What was expected, in words.
        expected_kind: &'static str,
        /// The format expected.
        expected: &'static str,
    },
    /// A point does not have exactly three coordinates.
    #[error("a point must have exactly 3 coordinates, found {len}")]
    PointArity {
        /// The number of elements found.
        len: usize,
    },
    /// A coordinate is not a valid exact number or is out of range.
    #[error("invalid coordinate: {0}")]
    Coordinate(#[source] NumberError),
    /// A face index is negative.
    #[error("face index {text} is negative; indices must be non-negative integers")]
    NegativeIndex {
        /// The (possibly truncated) literal text.
        text: String,
    },
    /// A face index has a fraction or an exponent.
    #[error(
        "face index {text} is not an integer literal; write indices as plain \
         non-negative integers without fraction or exponent"
    )]
    IndexNotInteger {
        /// The (possibly truncated) literal text.
        text: String,
    },
    /// A face index is larger than `u32::MAX`.
    #[error("face index {text} is too large; the largest allowed index is 4294967295")]
    IndexTooLarge {
        /// The (possibly truncated) literal text.
        text: String,
    },
    /// A name is the empty string.
    #[error("names must not be empty")]
    EmptyName,
    /// An optional number is outside its allowed range.
    #[error("{value} is out of range: {field} must be {allowed}")]
    OutOfRange {
        /// The field's name.
        field: &'static str,
        /// The (possibly truncated) value found.
        value: String,
        /// The allowed range, in words.
        allowed: &'static str,
    },
    /// `light.distribution` is not a known distribution.
    #[error("unknown distribution \"{found}\"; expected \"lambertian\" or \"isotropic\"")]
    UnknownDistribution {
        /// The (possibly truncated) value found.
        found: String,
    },
    /// A per-face list does not have one value per face.
    #[error("a per-face list needs one value per face: {faces} faces, {found} values")]
    PerFaceArity {
        /// The occluder's number of faces.
        faces: usize,
        /// The number of values found.
        found: usize,
    },
    /// An object has the same key twice (JSON leaves the meaning open).
    #[error("the key \"{key}\" appears twice in the same object; each key may appear once")]
    DuplicateKey {
        /// The (possibly truncated) key.
        key: String,
    },
    /// Two occluders, or two receivers, have the same name.
    #[error("duplicate name \"{name}\", already used by {first}")]
    DuplicateName {
        /// The (possibly truncated) repeated name.
        name: String,
        /// The path of the first object with that name, like `occluders[0]`.
        first: String,
    },
}

/// A JSON path, built on the stack while walking and rendered only on error.
#[derive(Clone, Copy)]
pub(super) enum Path<'a> {
    Root,
    Field(&'a Path<'a>, &'static str),
    Index(&'a Path<'a>, usize),
}

impl<'a> Path<'a> {
    pub(super) fn field(&'a self, name: &'static str) -> Path<'a> {
        Path::Field(self, name)
    }

    pub(super) fn index(&'a self, i: usize) -> Path<'a> {
        Path::Index(self, i)
    }

    pub(super) fn error(&self, kind: SceneErrorKind) -> SceneError {
        SceneError {
            path: self.to_string(),
            kind,
        }
    }
}

impl fmt::Display for Path<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Path::Root => f.write_str("$"),
            Path::Field(Path::Root, name) => f.write_str(name),
            Path::Field(parent, name) => write!(f, "{parent}.{name}"),
            Path::Index(parent, i) => write!(f, "{parent}[{i}]"),
        }
    }
}

/// Finds the first key repeated within one object of a valid JSON text, and
/// returns the error naming it with its path (`occluders[0].name` for a
/// second `name` in the first occluder). serde_json keeps the last of
/// repeated keys silently, so the readers scan the text for them first.
fn duplicate_key(text: &str) -> Option<SceneError> {
    enum Frame {
        Object {
            keys: std::collections::HashSet<String>,
            key: Option<String>,
            expect_key: bool,
        },
        Array(usize),
    }
    let render = |stack: &[Frame], last: &str| {
        let mut path = String::new();
        for f in stack {
            match f {
                Frame::Object { key: Some(k), .. } => {
                    if !path.is_empty() {
                        path.push('.');
                    }
                    path.push_str(&quote(k));
                }
                Frame::Object { .. } => {}
                Frame::Array(i) => path.push_str(&format!("[{i}]")),
            }
        }
        if !path.is_empty() {
            path.push('.');
        }
        path.push_str(&quote(last));
        path
    };
    let bytes = text.as_bytes();
    let mut stack: Vec<Frame> = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'{' => stack.push(Frame::Object {
                keys: Default::default(),
                key: None,
                expect_key: true,
            }),
            b'[' => stack.push(Frame::Array(0)),
            b'}' | b']' => {
                stack.pop();
            }
            b',' => match stack.last_mut() {
                Some(Frame::Object { expect_key, .. }) => *expect_key = true,
                Some(Frame::Array(n)) => *n += 1,
                None => {}
            },
            b'"' => {
                let start = i;
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
                let raw = &text[start..=i.min(bytes.len() - 1)];
                let n = stack.len();
                if let Some(Frame::Object {
                    keys,
                    key,
                    expect_key: expect @ true,
                }) = stack.last_mut()
                {
                    *expect = false;
                    let k: String = serde_json::from_str(raw).unwrap_or_default();
                    if !keys.insert(k.clone()) {
                        let path = render(&stack[..n - 1], &k);
                        return Some(SceneError {
                            path,
                            kind: SceneErrorKind::DuplicateKey { key: quote(&k) },
                        });
                    }
                    *key = Some(k);
                }
            }
            _ => {}
        }
        i += 1;
    }
    None
}

/// Parses JSON text for the readers: the size limit, a leading byte-order
/// mark skipped, serde_json's syntax errors with line and column, and
/// repeated keys refused.
pub(super) fn read_json(text: &str) -> Result<Json<'_>, SceneError> {
    let root = Path::Root;
    if text.len() > MAX_DOCUMENT_BYTES {
        return Err(root.error(SceneErrorKind::DocumentTooLarge { size: text.len() }));
    }
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let parsed = json::parse(text).map_err(|e| {
        root.error(SceneErrorKind::Syntax {
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        })
    })?;
    if parsed.repeated_key {
        if let Some(e) = duplicate_key(text) {
            return Err(e);
        }
    }
    Ok(parsed.value)
}

pub(super) fn wrong_type(path: &Path<'_>, expected: &'static str, found: &Json<'_>) -> SceneError {
    path.error(SceneErrorKind::WrongType {
        expected,
        found: found.type_name(),
    })
}

/// Checks that `v` is an object with only `allowed` fields.
pub(super) fn as_object<'v, 't>(
    v: &'v Json<'t>,
    path: &Path<'_>,
    allowed: &'static [&'static str],
) -> Result<&'v Object<'t>, SceneError> {
    let Json::Object(map) = v else {
        return Err(wrong_type(path, "an object", v));
    };
    if let Some(field) = map.keys().find(|k| !allowed.contains(k)) {
        return Err(path.error(SceneErrorKind::UnknownField {
            field: quote(field),
            allowed,
        }));
    }
    Ok(map)
}

pub(super) fn required<'v, 't>(
    map: &'v Object<'t>,
    path: &Path<'_>,
    field: &'static str,
) -> Result<&'v Json<'t>, SceneError> {
    map.get(field)
        .ok_or_else(|| path.error(SceneErrorKind::MissingField { field }))
}

/// The required field `field` of `map` (the object at `path`), parsed
/// by `parse` at the field's own path.
fn parse_field<T>(
    map: &Object<'_>,
    path: &Path<'_>,
    field: &'static str,
    parse: impl FnOnce(&Json<'_>, &Path<'_>) -> Result<T, SceneError>,
) -> Result<T, SceneError> {
    parse(required(map, path, field)?, &path.field(field))
}

/// The optional field `field` of `map` (the object at `path`): `None`
/// when absent, else parsed by `parse` at the field's own path.
fn parse_optional<T>(
    map: &Object<'_>,
    path: &Path<'_>,
    field: &'static str,
    parse: impl FnOnce(&Json<'_>, &Path<'_>) -> Result<T, SceneError>,
) -> Result<Option<T>, SceneError> {
    map.get(field)
        .map(|v| parse(v, &path.field(field)))
        .transpose()
}

pub(super) fn as_array<'v, 't>(
    v: &'v Json<'t>,
    path: &Path<'_>,
) -> Result<&'v [Json<'t>], SceneError> {
    match v {
        Json::Array(items) => Ok(items),
        _ => Err(wrong_type(path, "an array", v)),
    }
}

fn parse_coordinate(v: &Json<'_>, path: &Path<'_>) -> Result<Rational, SceneError> {
    let q = match v {
        Json::Number(n) => from_json_number(n),
        Json::String(s) => parse_exact_str(s),
        _ => return Err(wrong_type(path, "a number or a string", v)),
    }
    .map_err(|e| path.error(SceneErrorKind::Coordinate(e)))?;
    check_range(&q).map_err(|e| path.error(SceneErrorKind::Coordinate(e)))?;
    Ok(q)
}

fn parse_point(v: &Json<'_>, path: &Path<'_>) -> Result<Point, SceneError> {
    let items = as_array(v, path)?;
    let [x, y, z] = items else {
        return Err(path.error(SceneErrorKind::PointArity { len: items.len() }));
    };
    Ok([
        parse_coordinate(x, &path.index(0))?,
        parse_coordinate(y, &path.index(1))?,
        parse_coordinate(z, &path.index(2))?,
    ])
}

fn parse_points(v: &Json<'_>, path: &Path<'_>) -> Result<Vec<Point>, SceneError> {
    as_array(v, path)?
        .iter()
        .enumerate()
        .map(|(i, p)| parse_point(p, &path.index(i)))
        .collect()
}

fn parse_index(v: &Json<'_>, path: &Path<'_>) -> Result<usize, SceneError> {
    let Json::Number(n) = v else {
        return Err(wrong_type(path, "a non-negative integer", v));
    };
    let text: &str = n;
    if text.starts_with('-') {
        return Err(path.error(SceneErrorKind::NegativeIndex { text: quote(text) }));
    }
    if text.is_empty() || !text.bytes().all(|b| b.is_ascii_digit()) {
        return Err(path.error(SceneErrorKind::IndexNotInteger { text: quote(text) }));
    }
    let too_large = || path.error(SceneErrorKind::IndexTooLarge { text: quote(text) });
    let digits = text.trim_start_matches('0');
    if digits.len() > 10 {
        return Err(too_large());
    }
    let value: u64 = if digits.is_empty() {
        0
    } else {
        digits.parse().map_err(|_| too_large())?
    };
    let value = u32::try_from(value).map_err(|_| too_large())?;
    usize::try_from(value).map_err(|_| too_large())
}

fn parse_faces(v: &Json<'_>, path: &Path<'_>) -> Result<Vec<Vec<usize>>, SceneError> {
    as_array(v, path)?
        .iter()
        .enumerate()
        .map(|(i, face)| {
            let face_path = path.index(i);
            as_array(face, &face_path)?
                .iter()
                .enumerate()
                .map(|(j, index)| parse_index(index, &face_path.index(j)))
                .collect()
        })
        .collect()
}

fn parse_name(v: &Json<'_>, path: &Path<'_>) -> Result<String, SceneError> {
    match v {
        Json::String(s) if s.is_empty() => Err(path.error(SceneErrorKind::EmptyName)),
        Json::String(s) => Ok(s.to_string()),
        _ => Err(wrong_type(path, "a string", v)),
    }
}

/// An object of a root list whose names must be unique.
trait Named {
    fn name(&self) -> &str;
}

impl Named for OccluderDesc {
    fn name(&self) -> &str {
        &self.name
    }
}

impl Named for ReceiverDesc {
    fn name(&self) -> &str {
        &self.name
    }
}

/// Parses the root list `field` (required) of named objects with their
/// surface fields, noting each name already used in `duplicates`: the
/// objects and their surfaces, in order.
fn parse_named_list<T: Named + Send, O: Send>(
    map: &Object<'_>,
    root: &Path<'_>,
    field: &'static str,
    parse_item: impl Fn(&Json<'_>, &Path<'_>) -> Result<(T, SurfaceDesc), SceneError> + Sync,
    each: impl Fn(usize, T) -> O + Sync,
    duplicates: &mut Vec<SceneError>,
) -> Result<(Vec<O>, Vec<SurfaceDesc>), SceneError> {
    let v = required(map, root, field)?;
    let path = &root.field(field);
    let items = as_array(v, path)?;
    // Each item is parsed and handed to `each` in one task, on the rayon
    // pool for a long list: what `each` makes of the item is then freed by
    // the thread that allocated it. The first error in list order is the
    // one returned, as by a loop that stops at it.
    let one = |(i, item): (usize, &Json<'_>)| {
        let (parsed, surface) = parse_item(item, &path.index(i))?;
        let name = parsed.name().to_owned();
        Ok((name, each(i, parsed), surface))
    };
    let parsed: Vec<Result<(String, O, SurfaceDesc), SceneError>> = if items.len() >= PARALLEL_ITEMS
    {
        use rayon::prelude::*;
        items.par_iter().enumerate().map(one).collect()
    } else {
        items.iter().enumerate().map(one).collect()
    };
    let mut seen: HashMap<String, usize> = HashMap::with_capacity(items.len());
    let mut out = Vec::with_capacity(items.len());
    let mut surfaces = Vec::with_capacity(items.len());
    for (i, item) in parsed.into_iter().enumerate() {
        let (name, o, surface) = item?;
        if let Some(&first) = seen.get(&name) {
            duplicates.push(
                path.index(i)
                    .field("name")
                    .error(SceneErrorKind::DuplicateName {
                        name: quote(&name),
                        first: path.index(first).to_string(),
                    }),
            );
        } else {
            seen.insert(name, i);
        }
        out.push(o);
        surfaces.push(surface);
    }
    Ok((out, surfaces))
}

/// The length from which the items of a list are parsed in parallel
/// (below it, waking the pool costs more than it gives).
const PARALLEL_ITEMS: usize = 64;

const ROOT_FIELDS: &[&str] = &["format", "light", "occluders", "receivers", "camera"];
const LIGHT_FIELDS: &[&str] = &["q1", "q2", "intensity", "distribution"];
const OCCLUDER_FIELDS: &[&str] = &[
    "name",
    "vertices",
    "faces",
    "hull",
    "reflectance",
    "emission",
];
const RECEIVER_FIELDS: &[&str] = &[
    "name",
    "vertices",
    "plane_through",
    "reflectance",
    "emission",
];
const CAMERA_FIELDS: &[&str] = &["eye", "target", "up", "fov", "width", "height"];

/// The names accepted by `light.distribution`.
pub const DISTRIBUTIONS: &[&str] = &["lambertian", "isotropic"];

/// A photometric number: a JSON number or an exact string, like a
/// coordinate, checked against `[lo, hi]` (`hi = None`: no upper bound;
/// `open_lo`/`open_hi` exclude the ends).
struct Range {
    lo: i64,
    open_lo: bool,
    hi: Option<i64>,
    open_hi: bool,
    words: &'static str,
}

const NON_NEGATIVE: Range = Range {
    lo: 0,
    open_lo: false,
    hi: None,
    open_hi: false,
    words: "a number >= 0",
};
const UNIT: Range = Range {
    lo: 0,
    open_lo: false,
    hi: Some(1),
    open_hi: false,
    words: "a number in [0, 1]",
};
const FOV: Range = Range {
    lo: 0,
    open_lo: true,
    hi: Some(180),
    open_hi: true,
    words: "a number of degrees in (0, 180)",
};

fn parse_ranged(
    v: &Json<'_>,
    path: &Path<'_>,
    field: &'static str,
    range: &Range,
) -> Result<Rational, SceneError> {
    let q = parse_coordinate(v, path)?;
    let lo = Rational::from_integer(range.lo.into());
    let below = if range.open_lo { q <= lo } else { q < lo };
    let above = match range.hi {
        Some(hi) => {
            let hi = Rational::from_integer(hi.into());
            if range.open_hi {
                q >= hi
            } else {
                q > hi
            }
        }
        None => false,
    };
    if below || above {
        return Err(path.error(SceneErrorKind::OutOfRange {
            field,
            value: quote(&to_exact_string(&q)),
            allowed: range.words,
        }));
    }
    Ok(q)
}

fn parse_per_face(
    v: &Json<'_>,
    path: &Path<'_>,
    field: &'static str,
    range: &Range,
    faces: Option<usize>,
) -> Result<PerFace, SceneError> {
    match (v, faces) {
        (Json::Array(items), Some(n)) => {
            if items.len() != n {
                return Err(path.error(SceneErrorKind::PerFaceArity {
                    faces: n,
                    found: items.len(),
                }));
            }
            let values = items
                .iter()
                .enumerate()
                .map(|(i, x)| parse_ranged(x, &path.index(i), field, range))
                .collect::<Result<_, _>>()?;
            Ok(PerFace::Each(values))
        }
        (Json::Array(_), None) => Err(wrong_type(path, "a number or a string", v)),
        _ => Ok(PerFace::All(parse_ranged(v, path, field, range)?)),
    }
}

fn parse_surface(
    map: &Object<'_>,
    path: &Path<'_>,
    faces: Option<usize>,
) -> Result<SurfaceDesc, SceneError> {
    let reflectance = parse_optional(map, path, "reflectance", |v, p| {
        parse_per_face(v, p, "reflectance", &UNIT, faces)
    })?;
    let emission = parse_optional(map, path, "emission", |v, p| {
        parse_per_face(v, p, "emission", &NON_NEGATIVE, faces)
    })?;
    Ok(SurfaceDesc {
        reflectance,
        emission,
    })
}

fn parse_pixels(v: &Json<'_>, path: &Path<'_>, field: &'static str) -> Result<u32, SceneError> {
    let bad = || {
        path.error(SceneErrorKind::OutOfRange {
            field,
            value: quote(&v.to_value().to_string()),
            allowed: "an integer number of pixels in 1..=8192",
        })
    };
    let Json::Number(n) = v else {
        return Err(wrong_type(path, "an integer", v));
    };
    match n.parse::<u32>() {
        Ok(px) if (1..=8192).contains(&px) => Ok(px),
        _ => Err(bad()),
    }
}

fn parse_camera(v: &Json<'_>, path: &Path<'_>) -> Result<CameraDesc, SceneError> {
    let map = as_object(v, path, CAMERA_FIELDS)?;
    let eye = parse_field(map, path, "eye", parse_point)?;
    let target = parse_field(map, path, "target", parse_point)?;
    let up = parse_optional(map, path, "up", parse_point)?;
    let fov = parse_optional(map, path, "fov", |f, p| parse_ranged(f, p, "fov", &FOV))?;
    let width = parse_optional(map, path, "width", |w, p| parse_pixels(w, p, "width"))?;
    let height = parse_optional(map, path, "height", |h, p| parse_pixels(h, p, "height"))?;
    Ok(CameraDesc {
        eye,
        target,
        up,
        fov,
        width,
        height,
    })
}

/// A parsed light with its optional photometric fields.
type LightParts = (LightDesc, Option<Rational>, Option<String>);

fn parse_light(v: &Json<'_>, path: &Path<'_>) -> Result<LightParts, SceneError> {
    let map = as_object(v, path, LIGHT_FIELDS)?;
    let q1 = parse_field(map, path, "q1", parse_point)?;
    let q2 = parse_field(map, path, "q2", parse_point)?;
    let intensity = parse_optional(map, path, "intensity", |x, p| {
        parse_ranged(x, p, "intensity", &NON_NEGATIVE)
    })?;
    let distribution = match map.get("distribution") {
        None => None,
        Some(Json::String(s)) if DISTRIBUTIONS.contains(&&**s) => Some(s.to_string()),
        Some(Json::String(s)) => {
            return Err(path
                .field("distribution")
                .error(SceneErrorKind::UnknownDistribution { found: quote(s) }))
        }
        Some(other) => return Err(wrong_type(&path.field("distribution"), "a string", other)),
    };
    Ok((LightDesc { q1, q2 }, intensity, distribution))
}

fn parse_occluder(
    v: &Json<'_>,
    path: &Path<'_>,
) -> Result<(OccluderDesc, SurfaceDesc), SceneError> {
    let map = as_object(v, path, OCCLUDER_FIELDS)?;
    let name = parse_field(map, path, "name", parse_name)?;
    if let Some(points) = map.get("hull") {
        // the exact convex hull of the points: no vertices or faces beside it,
        // and one reflectance and emission for every face (the face count is
        // the hull builder's)
        for other in ["vertices", "faces"] {
            if map.contains_key(other) {
                return Err(path.field(other).error(SceneErrorKind::HullWithMesh));
            }
        }
        let vertices = parse_points(points, &path.field("hull"))?;
        let surface = parse_surface(map, path, None)?;
        return Ok((
            OccluderDesc {
                name,
                vertices,
                faces: Vec::new(),
                hull: true,
            },
            surface,
        ));
    }
    let vertices = parse_field(map, path, "vertices", parse_points)?;
    let faces = parse_field(map, path, "faces", parse_faces)?;
    let surface = parse_surface(map, path, Some(faces.len()))?;
    Ok((
        OccluderDesc {
            name,
            vertices,
            faces,
            hull: false,
        },
        surface,
    ))
}

fn parse_receiver(
    v: &Json<'_>,
    path: &Path<'_>,
) -> Result<(ReceiverDesc, SurfaceDesc), SceneError> {
    let map = as_object(v, path, RECEIVER_FIELDS)?;
    let name = parse_field(map, path, "name", parse_name)?;
    let vertices = parse_field(map, path, "vertices", parse_points)?;
    let plane_through = match map.get("plane_through") {
        None => None,
        Some(v) => {
            let p = path.field("plane_through");
            let faces = parse_faces(&Json::Array(vec![v.clone()]), &p)?;
            match faces[0].as_slice() {
                &[i, j, k] => Some([i, j, k]),
                _ => return Err(p.error(SceneErrorKind::PlaneThroughNotThree)),
            }
        }
    };
    let surface = parse_surface(map, path, None)?;
    Ok((
        ReceiverDesc {
            name,
            vertices,
            plane_through,
        },
        surface,
    ))
}

/// Parses a scene document in the `penumbra-scene/1` format.
///
/// The document may be at most [`MAX_DOCUMENT_BYTES`] long. Errors carry the
/// JSON path of the offending value (`$` for the whole document); JSON syntax
/// errors carry serde_json's line and column. A key repeated within one
/// object is an error naming the key and its path; a leading UTF-8
/// byte-order mark is skipped.
pub fn parse_scene(text: &str) -> Result<SceneDesc, SceneError> {
    let (desc, duplicates) = parse_scene_all(text)?;
    match duplicates.into_iter().next() {
        Some(e) => Err(e),
        None => Ok(desc),
    }
}

/// [`parse_scene`], except that repeated occluder or receiver names do not
/// stop the reading: the scene is returned with the list of those errors, so
/// that the geometric validation can still report every other problem
/// (`penumbra validate` reports them all). A scene with such errors is not
/// valid.
pub fn parse_scene_all(text: &str) -> Result<(SceneDesc, Vec<SceneError>), SceneError> {
    let (mut desc, occluders, duplicates) = parse_scene_with(text, |_| (), |_, _, o| o)?;
    desc.occluders = occluders;
    Ok((desc, duplicates))
}

/// [`parse_scene_all`] with each occluder handed, as soon as it is parsed,
/// to `each(&context, index, occluder)`, where `context` is made once from
/// the light: the description comes back without occluders, and the list
/// of what `each` made in their place, in scene order. The occluders of a
/// long list are parsed and handed over on the rayon pool, each on one
/// thread (scene intake validates each occluder there). The errors are
/// those of [`parse_scene_all`], in the same order.
pub fn parse_scene_with<C: Sync, O: Send>(
    text: &str,
    context: impl FnOnce(&LightDesc) -> C,
    each: impl Fn(&C, usize, OccluderDesc) -> O + Sync,
) -> Result<(SceneDesc, Vec<O>, Vec<SceneError>), SceneError> {
    let mut duplicates = Vec::new();
    let root = Path::Root;
    let value = read_json(text)?;
    if let Json::Object(m) = &value {
        let shadows_format = m.get("format").and_then(Json::as_str) == Some(SHADOWS_FORMAT);
        let unlabelled_shadows =
            !m.contains_key("format") && m.contains_key("pairs") && !m.contains_key("light");
        if shadows_format || unlabelled_shadows {
            return Err(root.error(SceneErrorKind::WrongDocument {
                found: "a shadows document (penumbra-shadows/1)",
                expected_kind: "a scene",
                expected: FORMAT,
            }));
        }
    }
    let map = as_object(&value, &root, ROOT_FIELDS)?;
    if let Some(format) = map.get("format") {
        let path = root.field("format");
        match format {
            Json::String(s) if s == FORMAT => {}
            Json::String(s) => {
                return Err(path.error(SceneErrorKind::UnsupportedFormat {
                    found: quote(s),
                    expected: FORMAT,
                }))
            }
            other => return Err(wrong_type(&path, "a string", other)),
        }
    }
    let (light, intensity, distribution) = parse_field(map, &root, "light", parse_light)?;
    let context = context(&light);
    let (occluders, occluder_surfaces) = parse_named_list(
        map,
        &root,
        "occluders",
        parse_occluder,
        |i, o| each(&context, i, o),
        &mut duplicates,
    )?;
    let (receivers, receiver_surfaces) = parse_named_list(
        map,
        &root,
        "receivers",
        parse_receiver,
        |_, r| r,
        &mut duplicates,
    )?;
    let camera = parse_optional(map, &root, "camera", parse_camera)?;
    // Canonical form: no trailing entries without fields, so that a scene
    // built with `OpticsDesc::default()` reads back equal.
    let trim = |mut v: Vec<SurfaceDesc>| {
        while v.last() == Some(&SurfaceDesc::default()) {
            v.pop();
        }
        v
    };
    let occluder_surfaces = trim(occluder_surfaces);
    let receiver_surfaces = trim(receiver_surfaces);
    Ok((
        SceneDesc {
            light,
            occluders: Vec::new(),
            receivers,
            optics: OpticsDesc {
                intensity,
                distribution,
                occluders: occluder_surfaces,
                receivers: receiver_surfaces,
                camera,
            },
        },
        occluders,
        duplicates,
    ))
}

/// Parses a list of points for `penumbra classify --points`: either a bare
/// JSON array of points or an object `{"points": [...]}`, with the same number
/// rules as scenes.
pub fn parse_point_list(text: &str) -> Result<Vec<Point>, SceneError> {
    let root = Path::Root;
    let value = read_json(text)?;
    match &value {
        Json::Array(_) => parse_points(&value, &root),
        _ => {
            let map = as_object(&value, &root, &["points"])?;
            parse_field(map, &root, "points", parse_points)
        }
    }
}

fn point_json(p: &Point) -> Value {
    Value::Array(
        p.iter()
            .map(|c| Value::String(to_exact_string(c)))
            .collect(),
    )
}

fn points_json(points: &[Point]) -> Value {
    Value::Array(points.iter().map(point_json).collect())
}

impl SceneDesc {
    /// Writes the scene as a `penumbra-scene/1` document.
    ///
    /// Coordinates are written as exact strings (`"1/3"`, `"-2"`), so that
    /// [`parse_scene`] of the written text gives back the same scene for any
    /// scene that [`parse_scene`] produced (more generally, for any scene
    /// whose names are non-empty and unique, whose coordinates pass
    /// [`check_range`] and whose face indices are at most `u32::MAX`).
    pub fn to_json(&self) -> Value {
        let mut light = Map::new();
        light.insert("q1".to_owned(), point_json(&self.light.q1));
        light.insert("q2".to_owned(), point_json(&self.light.q2));
        if let Some(i) = &self.optics.intensity {
            light.insert("intensity".to_owned(), Value::String(to_exact_string(i)));
        }
        if let Some(d) = &self.optics.distribution {
            light.insert("distribution".to_owned(), Value::String(d.clone()));
        }

        let occluders = list_json(&self.occluders, &self.optics.occluders, |o, m| {
            if o.hull {
                m.insert("hull".to_owned(), points_json(&o.vertices));
            } else {
                m.insert("vertices".to_owned(), points_json(&o.vertices));
                let faces = o.faces.iter().map(|f| indices_json(f)).collect();
                m.insert("faces".to_owned(), Value::Array(faces));
            }
        });
        let receivers = list_json(&self.receivers, &self.optics.receivers, |r, m| {
            m.insert("vertices".to_owned(), points_json(&r.vertices));
            if let Some(ijk) = r.plane_through {
                m.insert("plane_through".to_owned(), indices_json(&ijk));
            }
        });

        let mut root = Map::new();
        root.insert("format".to_owned(), Value::String(FORMAT.to_owned()));
        root.insert("light".to_owned(), Value::Object(light));
        root.insert("occluders".to_owned(), Value::Array(occluders));
        root.insert("receivers".to_owned(), Value::Array(receivers));
        if let Some(c) = &self.optics.camera {
            root.insert("camera".to_owned(), camera_json(c));
        }
        Value::Object(root)
    }
}

/// The objects of a root list (`occluders`, `receivers`) as JSON: each
/// one's `name`, the fields `fields` writes, then its surface fields.
fn list_json<T: Named>(
    items: &[T],
    surfaces: &[SurfaceDesc],
    fields: impl Fn(&T, &mut Map<String, Value>),
) -> Vec<Value> {
    items
        .iter()
        .enumerate()
        .map(|(i, item)| {
            let mut m = Map::new();
            m.insert("name".to_owned(), Value::String(item.name().to_owned()));
            fields(item, &mut m);
            surface_json(&mut m, surfaces.get(i));
            Value::Object(m)
        })
        .collect()
}

/// Vertex indices as a JSON array.
fn indices_json(indices: &[usize]) -> Value {
    Value::Array(indices.iter().map(|&i| Value::from(i)).collect())
}

fn per_face_json(v: &PerFace) -> Value {
    match v {
        PerFace::All(q) => Value::String(to_exact_string(q)),
        PerFace::Each(qs) => Value::Array(
            qs.iter()
                .map(|q| Value::String(to_exact_string(q)))
                .collect(),
        ),
    }
}

fn surface_json(m: &mut Map<String, Value>, surface: Option<&SurfaceDesc>) {
    let Some(s) = surface else { return };
    if let Some(r) = &s.reflectance {
        m.insert("reflectance".to_owned(), per_face_json(r));
    }
    if let Some(e) = &s.emission {
        m.insert("emission".to_owned(), per_face_json(e));
    }
}

fn camera_json(c: &CameraDesc) -> Value {
    let mut m = Map::new();
    m.insert("eye".to_owned(), point_json(&c.eye));
    m.insert("target".to_owned(), point_json(&c.target));
    if let Some(up) = &c.up {
        m.insert("up".to_owned(), point_json(up));
    }
    if let Some(fov) = &c.fov {
        m.insert("fov".to_owned(), Value::String(to_exact_string(fov)));
    }
    if let Some(w) = c.width {
        m.insert("width".to_owned(), Value::from(w));
    }
    if let Some(h) = c.height {
        m.insert("height".to_owned(), Value::from(h));
    }
    Value::Object(m)
}

#[cfg(test)]
mod tests;
