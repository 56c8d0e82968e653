//! Compact pretty-printing of JSON: objects and nested arrays indented, arrays
//! of scalars (a point, an interval, an index loop) kept on one line.

use serde_json::Value;

/// `value` as indented JSON text.
pub fn to_pretty(value: &Value) -> String {
    let mut out = String::new();
    write(value, 0, &mut out);
    out
}

/// `value` as indented JSON text written at nesting depth `indent` (its
/// inner lines indented as they are inside a document at that depth; the
/// first line is not padded).
pub fn to_pretty_at(value: &Value, indent: usize) -> String {
    let mut out = String::new();
    write(value, indent, &mut out);
    out
}

/// Appends `v` (not an array or object) as serde_json writes it: numbers by
/// their `Display` (serde_json's own digits), strings that need no escape
/// as they are, anything else through serde_json.
fn push_scalar(v: &Value, out: &mut String) {
    use std::fmt::Write;
    match v {
        Value::Null => out.push_str("null"),
        Value::Bool(b) => out.push_str(if *b { "true" } else { "false" }),
        Value::Number(n) => {
            let _ = write!(out, "{n}");
        }
        Value::String(s) => push_string(s, out),
        // serde_json cannot fail on a Value.
        _ => out.push_str(&serde_json::to_string(v).unwrap_or_default()),
    }
}

/// Appends `s` as a JSON string, as serde_json writes it.
pub(crate) fn push_string(s: &str, out: &mut String) {
    if s.bytes().all(|b| b >= 0x20 && b != b'"' && b != b'\\') {
        out.push('"');
        out.push_str(s);
        out.push('"');
    } else {
        out.push_str(&serde_json::to_string(s).unwrap_or_default());
    }
}

/// Appends an array of scalars on one line, `[a, b, ...]`, each item
/// written by `scalar`.
pub(crate) fn push_flat<T>(items: &[T], out: &mut String, mut scalar: impl FnMut(&T, &mut String)) {
    out.push('[');
    for (i, x) in items.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        scalar(x, out);
    }
    out.push(']');
}

fn pad(n: usize, out: &mut String) {
    for _ in 0..n {
        out.push_str("  ");
    }
}

fn is_flat(v: &Value) -> bool {
    match v {
        Value::Array(a) => a
            .iter()
            .all(|x| !matches!(x, Value::Array(_) | Value::Object(_))),
        _ => false,
    }
}

fn write(v: &Value, indent: usize, out: &mut String) {
    match v {
        Value::Array(a) if a.is_empty() => out.push_str("[]"),
        Value::Array(a) if is_flat(v) => push_flat(a, out, push_scalar),
        Value::Array(a) => {
            out.push_str("[\n");
            for (i, x) in a.iter().enumerate() {
                pad(indent + 1, out);
                write(x, indent + 1, out);
                out.push_str(if i + 1 < a.len() { ",\n" } else { "\n" });
            }
            pad(indent, out);
            out.push(']');
        }
        Value::Object(m) if m.is_empty() => out.push_str("{}"),
        Value::Object(m) => {
            out.push_str("{\n");
            for (i, (k, x)) in m.iter().enumerate() {
                pad(indent + 1, out);
                push_string(k, out);
                out.push_str(": ");
                write(x, indent + 1, out);
                out.push_str(if i + 1 < m.len() { ",\n" } else { "\n" });
            }
            pad(indent, out);
            out.push('}');
        }
        _ => push_scalar(v, out),
    }
}

/// A document `{"field": value, ..., "key": [item, ...]}` written as its
/// items come, for lists longer than is worth holding at once:
/// [`ListWriter::begin`] with the fields before the list, [`ListWriter::items`]
/// for each chunk of items in order, then [`ListWriter::finish`]. The bytes
/// are those of [`to_pretty`] on the whole document (without a final
/// newline) when the fields and the key are in the order `to_pretty` writes
/// an object's keys (sorted) and every item is an object or an array holding
/// one (a list of such items is never written on one line).
pub struct ListWriter<W: std::io::Write> {
    out: W,
    written: usize,
}

impl<W: std::io::Write> ListWriter<W> {
    /// Writes the document's head: the `fields` in order, then `key`.
    pub fn begin(mut out: W, fields: &[(&str, &Value)], key: &str) -> std::io::Result<Self> {
        out.write_all(b"{\n")?;
        for (name, value) in fields {
            let mut quoted = String::new();
            push_string(name, &mut quoted);
            writeln!(out, "  {quoted}: {},", to_pretty_at(value, 1))?;
        }
        let mut quoted = String::new();
        push_string(key, &mut quoted);
        write!(out, "  {quoted}: ")?;
        Ok(ListWriter { out, written: 0 })
    }

    /// Writes the next items, each the text [`to_pretty_at`] gives at depth
    /// 2.
    pub fn items(&mut self, parts: &[String]) -> std::io::Result<()> {
        for part in parts {
            let gap: &[u8] = if self.written == 0 {
                b"[\n    "
            } else {
                b",\n    "
            };
            self.out.write_all(gap)?;
            self.out.write_all(part.as_bytes())?;
            self.written += 1;
        }
        Ok(())
    }

    /// Writes the document's tail and hands back the output.
    pub fn finish(mut self) -> std::io::Result<W> {
        let tail: &[u8] = if self.written == 0 {
            b"[]\n}"
        } else {
            b"\n  ]\n}"
        };
        self.out.write_all(tail)?;
        Ok(self.out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The streamed document is `to_pretty` of the whole one, with no
    /// item, one, and several, each item written in its own chunk or all
    /// in one.
    #[test]
    fn list_writer_writes_the_bytes_of_the_whole_document() {
        let item = |i: usize| -> Value {
            serde_json::json!({"p": [i, "1/3"], "q": {"r": [[i], []], "s": null}})
        };
        for n in [0usize, 1, 2, 5] {
            let items: Vec<Value> = (0..n).map(item).collect();
            let whole = to_pretty(&serde_json::json!({
                "format": "f/1", "kernel": {"k": [1]}, "list": items,
            }));
            for chunk in [1usize, 3, 8] {
                let fields = [
                    ("format", &Value::from("f/1")),
                    ("kernel", &serde_json::json!({"k": [1]})),
                ];
                let mut w = ListWriter::begin(Vec::new(), &fields, "list").unwrap();
                for part in items.chunks(chunk) {
                    let texts: Vec<String> = part.iter().map(|v| to_pretty_at(v, 2)).collect();
                    w.items(&texts).unwrap();
                }
                let bytes = w.finish().unwrap();
                assert_eq!(
                    String::from_utf8(bytes).unwrap(),
                    whole,
                    "{n} items, chunks of {chunk}"
                );
            }
        }
    }

    /// The scalars are written as serde_json writes them: strings with and
    /// without characters to escape (quotes, backslashes, every control
    /// character, DEL, non-ASCII), integers, binary64 values of every
    /// kind, booleans and null.
    #[test]
    fn scalars_are_serde_jsons_bytes() {
        let mut strings: Vec<String> = vec![
            "".into(),
            "-12/7".into(),
            "a\"b".into(),
            "back\\slash".into(),
            "\u{7f}é→".into(),
        ];
        strings.extend((0u8..0x20).map(|c| format!("x{}y", c as char)));
        let mut values: Vec<Value> = strings.iter().map(|s| Value::from(s.as_str())).collect();
        for v in [
            0.0,
            -0.0,
            1.5,
            0.1,
            1e300,
            5e-324,
            -2.5e-8,
            123456789.0,
            f64::MAX,
        ] {
            values.push(Value::from(v));
        }
        values.extend([Value::from(0), Value::from(-7i64), Value::from(u64::MAX)]);
        values.extend([Value::Bool(true), Value::Bool(false), Value::Null]);
        for v in &values {
            let mut out = String::new();
            push_scalar(v, &mut out);
            assert_eq!(out, serde_json::to_string(v).unwrap(), "{v:?}");
        }
        for s in &strings {
            let mut out = String::new();
            push_string(s, &mut out);
            assert_eq!(out, serde_json::to_string(s).unwrap(), "{s:?}");
        }
    }

    #[test]
    fn round_trips_and_keeps_points_on_one_line() {
        let v: Value =
            serde_json::from_str(r#"{"a": [["1/3", "0", 2.5]], "b": {"c": []}, "d": "x\"y"}"#)
                .unwrap();
        let text = to_pretty(&v);
        assert!(text.contains(r#"["1/3", "0", 2.5]"#), "{text}");
        let back: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(back, v);
    }
}
