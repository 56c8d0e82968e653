//! A lean JSON tree for the readers: numbers and strings borrowed from the
//! text, objects as lists of entries, one allocation per array or object.
//!
//! The readers used to walk serde_json's `Value`, built with the
//! `arbitrary_precision` and `preserve_order` features: every number a heap
//! string inside a 72-byte value, every object an index map. On a scene of
//! 100,000 tetrahedra that tree was most of the reading time and the peak
//! of the whole run's memory. [`parse`] builds this tree instead, in one
//! pass that also notes whether any object repeats a key.
//!
//! serde_json stays the reference for what is JSON: whenever this parser
//! refuses a text, [`parse`] asks serde_json, whose error (with its line and
//! column) is the answer; if serde_json accepts a text this parser refused
//! (never seen; it would be a bug here), its tree is converted and used. So
//! the readers accept exactly the texts they accepted before, report the
//! same syntax errors, and see the same numbers: a number is the text
//! serde_json's `arbitrary_precision` feature kept of it (the literal text,
//! with its exponent spelled `e`, sign, digits).

use serde_json::Value;
use std::borrow::Cow;

/// Deepest nesting of arrays and objects this parser builds; deeper texts
/// go to serde_json, whose own limit (it refuses 128 levels) decides.
const MAX_DEPTH: usize = 127;

/// A JSON value.
#[derive(Debug, Clone, PartialEq)]
pub enum Json<'t> {
    /// `null`.
    Null,
    /// `true` or `false`.
    Bool(bool),
    /// A number, as its literal text (valid JSON number syntax), except that
    /// an exponent is written `e`, a sign and its digits, as serde_json's
    /// `arbitrary_precision` text of it is.
    Number(Cow<'t, str>),
    /// A string, unescaped.
    String(Cow<'t, str>),
    /// An array.
    Array(Vec<Json<'t>>),
    /// An object, entries in text order.
    Object(Object<'t>),
}

/// A JSON object: its entries in text order. When a key is repeated, the
/// readers refuse the document (see [`Parsed::repeated_key`]), so lookups
/// need not choose between entries.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Object<'t> {
    entries: Vec<(Cow<'t, str>, Json<'t>)>,
}

impl<'t> Object<'t> {
    /// The value of `key`, if present (the last one, as serde_json keeps).
    pub fn get(&self, key: &str) -> Option<&Json<'t>> {
        self.entries
            .iter()
            .rev()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v)
    }

    /// Whether `key` is present.
    pub fn contains_key(&self, key: &str) -> bool {
        self.get(key).is_some()
    }

    /// The keys, in text order.
    pub fn keys(&self) -> impl Iterator<Item = &str> {
        self.entries.iter().map(|(k, _)| &**k)
    }
}

impl<'t> Json<'t> {
    /// The string, if this is one.
    pub fn as_str(&self) -> Option<&str> {
        match self {
            Json::String(s) => Some(s),
            _ => None,
        }
    }

    /// The object, if this is one.
    pub fn as_object(&self) -> Option<&Object<'t>> {
        match self {
            Json::Object(o) => Some(o),
            _ => None,
        }
    }

    /// The JSON type, in words, for error messages.
    pub fn type_name(&self) -> &'static str {
        match self {
            Json::Null => "null",
            Json::Bool(_) => "a boolean",
            Json::Number(_) => "a number",
            Json::String(_) => "a string",
            Json::Array(_) => "an array",
            Json::Object(_) => "an object",
        }
    }

    /// The same value as serde_json's tree (for error messages that quote a
    /// value, and for tests).
    pub fn to_value(&self) -> Value {
        match self {
            Json::Null => Value::Null,
            Json::Bool(b) => Value::Bool(*b),
            // the text is valid number syntax, so serde_json reads it back
            // as the same number (its literal text, with arbitrary_precision)
            Json::Number(n) => serde_json::from_str(n).unwrap_or(Value::Null),
            Json::String(s) => Value::String(s.to_string()),
            Json::Array(a) => Value::Array(a.iter().map(Json::to_value).collect()),
            Json::Object(o) => Value::Object(
                o.entries
                    .iter()
                    .map(|(k, v)| (k.to_string(), v.to_value()))
                    .collect(),
            ),
        }
    }

    /// serde_json's tree as this tree (owned strings).
    pub fn from_value(v: &Value) -> Json<'static> {
        match v {
            Value::Null => Json::Null,
            Value::Bool(b) => Json::Bool(*b),
            Value::Number(n) => Json::Number(Cow::Owned(n.as_str().to_owned())),
            Value::String(s) => Json::String(Cow::Owned(s.clone())),
            Value::Array(a) => Json::Array(a.iter().map(Json::from_value).collect()),
            Value::Object(m) => Json::Object(Object {
                entries: m
                    .iter()
                    .map(|(k, v)| (Cow::Owned(k.clone()), Json::from_value(v)))
                    .collect(),
            }),
        }
    }
}

/// A parsed text.
#[derive(Debug)]
pub struct Parsed<'t> {
    /// The root value.
    pub value: Json<'t>,
    /// Whether some object has the same key twice. The readers then name the
    /// first such key by a scan of the text (`scene::duplicate_key`).
    pub repeated_key: bool,
}

/// Parses `text` as one JSON value (whitespace around it allowed), or
/// returns serde_json's error for it (see the module documentation).
pub fn parse(text: &str) -> Result<Parsed<'_>, serde_json::Error> {
    let mut p = Parser {
        bytes: text.as_bytes(),
        text,
        at: 0,
        repeated_key: false,
    };
    let fast = p.value(0).and_then(|v| {
        p.skip_ws();
        if p.at == p.bytes.len() {
            Some(v)
        } else {
            None
        }
    });
    match fast {
        Some(value) => Ok(Parsed {
            value,
            repeated_key: p.repeated_key,
        }),
        None => {
            let v: Value = serde_json::from_str(text)?;
            // serde_json accepted what this parser did not: use its tree.
            // It keeps the last of repeated keys and cannot tell whether
            // there were any, so the readers' scan of the text decides.
            Ok(Parsed {
                value: Json::from_value(&v),
                repeated_key: true,
            })
        }
    }
}

struct Parser<'t> {
    bytes: &'t [u8],
    text: &'t str,
    at: usize,
    repeated_key: bool,
}

impl<'t> Parser<'t> {
    fn skip_ws(&mut self) {
        while let Some(b' ' | b'\t' | b'\n' | b'\r') = self.bytes.get(self.at) {
            self.at += 1;
        }
    }

    fn peek(&self) -> Option<u8> {
        self.bytes.get(self.at).copied()
    }

    /// Consumes `word` (after its first byte was seen), or fails.
    fn literal(&mut self, word: &[u8]) -> Option<()> {
        if self.bytes[self.at..].starts_with(word) {
            self.at += word.len();
            Some(())
        } else {
            None
        }
    }

    fn value(&mut self, depth: usize) -> Option<Json<'t>> {
        self.skip_ws();
        match self.peek()? {
            b'{' => self.object(depth + 1),
            b'[' => self.array(depth + 1),
            b'"' => self.string().map(Json::String),
            b'-' | b'0'..=b'9' => self.number(),
            b't' => self.literal(b"true").map(|()| Json::Bool(true)),
            b'f' => self.literal(b"false").map(|()| Json::Bool(false)),
            b'n' => self.literal(b"null").map(|()| Json::Null),
            _ => None,
        }
    }

    fn array(&mut self, depth: usize) -> Option<Json<'t>> {
        if depth > MAX_DEPTH {
            return None;
        }
        self.at += 1; // '['
        let mut items = Vec::new();
        self.skip_ws();
        if self.peek()? == b']' {
            self.at += 1;
            return Some(Json::Array(items));
        }
        loop {
            items.push(self.value(depth)?);
            self.skip_ws();
            match self.peek()? {
                b',' => self.at += 1,
                b']' => {
                    self.at += 1;
                    return Some(Json::Array(items));
                }
                _ => return None,
            }
        }
    }

    fn object(&mut self, depth: usize) -> Option<Json<'t>> {
        if depth > MAX_DEPTH {
            return None;
        }
        self.at += 1; // '{'
        let mut entries: Vec<(Cow<'t, str>, Json<'t>)> = Vec::new();
        self.skip_ws();
        if self.peek()? == b'}' {
            self.at += 1;
            return Some(Json::Object(Object { entries }));
        }
        loop {
            self.skip_ws();
            if self.peek()? != b'"' {
                return None;
            }
            let key = self.string()?;
            self.skip_ws();
            if self.peek()? != b':' {
                return None;
            }
            self.at += 1;
            let value = self.value(depth)?;
            if !self.repeated_key && entries.iter().any(|(k, _)| *k == key) {
                self.repeated_key = true;
            }
            entries.push((key, value));
            self.skip_ws();
            match self.peek()? {
                b',' => self.at += 1,
                b'}' => {
                    self.at += 1;
                    return Some(Json::Object(Object { entries }));
                }
                _ => return None,
            }
        }
    }

    /// A number's literal text, checked against the JSON grammar:
    /// `-? (0 | [1-9][0-9]*) (. [0-9]+)? ([eE] [+-]? [0-9]+)?`.
    fn number(&mut self) -> Option<Json<'t>> {
        let start = self.at;
        let digits = |p: &mut Parser<'t>| {
            let from = p.at;
            while let Some(b'0'..=b'9') = p.peek() {
                p.at += 1;
            }
            p.at > from
        };
        if self.peek() == Some(b'-') {
            self.at += 1;
        }
        match self.peek()? {
            b'0' => self.at += 1,
            b'1'..=b'9' => {
                digits(self);
            }
            _ => return None,
        }
        if self.peek() == Some(b'.') {
            self.at += 1;
            if !digits(self) {
                return None;
            }
        }
        if let Some(b'e' | b'E') = self.peek() {
            let mantissa_end = self.at;
            self.at += 1;
            let sign = match self.peek() {
                Some(b'-') => {
                    self.at += 1;
                    '-'
                }
                Some(b'+') => {
                    self.at += 1;
                    '+'
                }
                _ => '+',
            };
            let digits_start = self.at;
            if !digits(self) {
                return None;
            }
            // serde_json's text of a number writes its exponent as `e`, a
            // sign and the digits (`1E5` is `1e+5`): the same here
            let text = &self.text[start..self.at];
            let normal =
                self.text.as_bytes()[mantissa_end] == b'e' && digits_start > mantissa_end + 1;
            if !normal {
                let mut t = String::with_capacity(text.len() + 1);
                t.push_str(&self.text[start..mantissa_end]);
                t.push('e');
                t.push(sign);
                t.push_str(&self.text[digits_start..self.at]);
                return Some(Json::Number(Cow::Owned(t)));
            }
        }
        Some(Json::Number(Cow::Borrowed(&self.text[start..self.at])))
    }

    /// A string (the opening quote not yet consumed), borrowed when it has
    /// no escape.
    fn string(&mut self) -> Option<Cow<'t, str>> {
        self.at += 1; // '"'
        let start = self.at;
        loop {
            match *self.bytes.get(self.at)? {
                b'"' => {
                    let s = &self.text[start..self.at];
                    self.at += 1;
                    return Some(Cow::Borrowed(s));
                }
                b'\\' => break,
                0..=0x1f => return None,
                _ => self.at += 1,
            }
        }
        // with escapes: decode into an owned string
        let mut out = String::from(&self.text[start..self.at]);
        loop {
            match *self.bytes.get(self.at)? {
                b'"' => {
                    self.at += 1;
                    return Some(Cow::Owned(out));
                }
                b'\\' => {
                    self.at += 1;
                    let c = match *self.bytes.get(self.at)? {
                        b'"' => '"',
                        b'\\' => '\\',
                        b'/' => '/',
                        b'b' => '\u{8}',
                        b'f' => '\u{c}',
                        b'n' => '\n',
                        b'r' => '\r',
                        b't' => '\t',
                        b'u' => {
                            self.at += 1;
                            let hi = self.hex4()?;
                            let code = if (0xD800..0xDC00).contains(&hi) {
                                // a high surrogate must be followed by a low one
                                if !self.bytes[self.at..].starts_with(b"\\u") {
                                    return None;
                                }
                                self.at += 2;
                                let lo = self.hex4()?;
                                if !(0xDC00..0xE000).contains(&lo) {
                                    return None;
                                }
                                0x10000 + ((hi - 0xD800) << 10) + (lo - 0xDC00)
                            } else if (0xDC00..0xE000).contains(&hi) {
                                return None;
                            } else {
                                hi
                            };
                            out.push(char::from_u32(code)?);
                            continue;
                        }
                        _ => return None,
                    };
                    out.push(c);
                    self.at += 1;
                }
                0..=0x1f => return None,
                _ => {
                    // copy the run up to the next quote or escape (whole
                    // UTF-8 characters: both delimiters are ASCII)
                    let from = self.at;
                    while let Some(&b) = self.bytes.get(self.at) {
                        if b == b'"' || b == b'\\' || b < 0x20 {
                            break;
                        }
                        self.at += 1;
                    }
                    out.push_str(&self.text[from..self.at]);
                }
            }
        }
    }

    /// Four hex digits (after `\u`), as a code unit.
    fn hex4(&mut self) -> Option<u32> {
        let h = self.bytes.get(self.at..self.at + 4)?;
        let mut v = 0u32;
        for &b in h {
            v = v * 16 + (b as char).to_digit(16)?;
        }
        self.at += 4;
        Some(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tree serde_json builds for `text`, or `None` if it refuses it.
    fn serde_tree(text: &str) -> Option<Value> {
        serde_json::from_str(text).ok()
    }

    /// This parser's own answer, without the serde_json fallback.
    fn own(text: &str) -> Option<Json<'_>> {
        let mut p = Parser {
            bytes: text.as_bytes(),
            text,
            at: 0,
            repeated_key: false,
        };
        let v = p.value(0)?;
        p.skip_ws();
        (p.at == text.len()).then_some(v)
    }

    #[test]
    fn accepts_and_refuses_what_serde_json_does() {
        let texts = [
            "0",
            "-0",
            "1.5e-3",
            "1E+400",
            "-12.0E5",
            "01",
            "1.",
            ".5",
            "-",
            "1e",
            "+1",
            "\"a\"",
            "\"\\u00e9\\ud83d\\ude00\"",
            "\"\\ud83d\"",
            "\"\\udc00\"",
            "\"\\x\"",
            "\"tab\there\"",
            "[1, 2,]",
            "[1 2]",
            "{\"a\":1,}",
            "{\"a\" 1}",
            "{1:2}",
            "[[[]]]",
            " {\"k\": [true, false, null]} ",
            "[1] x",
            "tru",
            "nul",
            "[",
            "{\"a\": {\"b\": [1, {\"c\": \"d\\\"e\"}]}}",
            "\"\\/\\b\\f\\n\\r\\t\"",
            "[1e5, -0.0, 123456789012345678901234567890]",
            "\"é😀\"",
            "",
        ];
        for t in texts {
            let s = serde_tree(t);
            let o = own(t);
            assert_eq!(o.is_some(), s.is_some(), "{t:?}");
            if let (Some(o), Some(s)) = (o, s) {
                assert_eq!(o.to_value(), s, "{t:?}");
            }
            // and through the fallback, the same answer always
            match (parse(t), serde_tree(t)) {
                (Ok(p), Some(s)) => assert_eq!(p.value.to_value(), s, "{t:?}"),
                (Err(e), None) => {
                    let se = serde_json::from_str::<Value>(t).unwrap_err();
                    assert_eq!(e.to_string(), se.to_string());
                }
                (a, b) => panic!("{t:?}: {a:?} against {b:?}"),
            }
        }
    }

    #[test]
    fn nesting_past_the_limit_goes_to_serde_json() {
        for depth in [126, 127, 128, 129, 200] {
            let t = format!("{}{}", "[".repeat(depth), "]".repeat(depth));
            assert_eq!(parse(&t).is_ok(), serde_tree(&t).is_some(), "depth {depth}");
        }
    }

    #[test]
    fn numbers_keep_their_literal_text() {
        for t in [
            "0.1",
            "1e400",
            "-0",
            "2.50",
            "1E-7",
            "1e+5",
            "1E+05",
            "-3.5e-0",
            "100000000000000000000000",
        ] {
            let Json::Number(n) = own(t).unwrap() else {
                panic!("{t}")
            };
            let Value::Number(s) = serde_tree(t).unwrap() else {
                panic!("{t}")
            };
            assert_eq!(&*n, s.as_str());
            // the text as written, up to the exponent's spelling
            let spelled = t.replace('E', "e");
            assert_eq!(n.replace("e+", "e"), spelled.replace("e+", "e"));
        }
    }

    #[test]
    fn repeated_keys_are_noticed_at_any_depth() {
        for (t, repeated) in [
            ("{\"a\": 1, \"b\": 2}", false),
            ("{\"a\": 1, \"a\": 2}", true),
            ("[{\"a\": 1}, {\"a\": 2}]", false),
            ("{\"x\": {\"a\": 1, \"b\": {\"a\": 3}}}", false),
            ("{\"x\": [{\"q\": 1, \"\\u0071\": 2}]}", true),
        ] {
            assert_eq!(parse(t).unwrap().repeated_key, repeated, "{t}");
        }
        // and the lookup takes the last, as serde_json's tree does
        let p = parse("{\"a\": 1, \"a\": 2}").unwrap();
        assert_eq!(
            p.value.as_object().unwrap().get("a"),
            Some(&Json::Number("2".into()))
        );
    }

    /// Random texts near JSON: every answer is serde_json's.
    #[test]
    fn random_texts_agree_with_serde_json() {
        let pieces = [
            "{",
            "}",
            "[",
            "]",
            ",",
            ":",
            " ",
            "\"k\"",
            "\"a\\\"b\"",
            "1",
            "-2.5e3",
            "0",
            "true",
            "null",
            "\"\\u00e9\"",
            "\"x",
            "01",
            "\n",
        ];
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut accepted = 0;
        for _ in 0..20_000 {
            let len = 1 + next() % 12;
            let t: String = (0..len)
                .map(|_| pieces[(next() % pieces.len() as u64) as usize])
                .collect();
            let s = serde_tree(&t);
            let o = own(&t);
            assert_eq!(o.is_some(), s.is_some(), "{t:?}");
            if let (Some(o), Some(s)) = (o, s) {
                accepted += 1;
                assert_eq!(o.to_value(), s, "{t:?}");
            }
        }
        assert!(accepted > 500, "only {accepted} valid texts drawn");
    }
}
