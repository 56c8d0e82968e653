//! Escaping text for XML: the one escape used by every XML the crate and its
//! binary write (SVG pictures, illuminance maps, the JUnit report of a
//! checked corpus, the plots of the reports).

/// `s` escaped for XML character data and attribute values (quoted with
/// either `"` or `'`): `&`, `<`, `>`, `"` and `'` become entities, and the
/// control characters XML 1.0 cannot hold at all (below U+0020 except tab,
/// line feed and carriage return) become U+FFFD.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if (c as u32) < 0x20 && !matches!(c, '\t' | '\n' | '\r') => out.push('\u{fffd}'),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::escape;

    /// Unescapes the five entities (the inverse on escaped text).
    fn unescape(s: &str) -> String {
        s.replace("&lt;", "<")
            .replace("&gt;", ">")
            .replace("&quot;", "\"")
            .replace("&apos;", "'")
            .replace("&amp;", "&")
    }

    #[test]
    fn escaped_text_has_no_markup_and_round_trips() {
        for s in [
            "",
            "plain",
            "a<b & \"c\" 'd'>",
            "&amp;",
            "x\ty\nz\r",
            "ü → ∞",
        ] {
            let e = escape(s);
            assert!(!e.contains(['<', '>', '"', '\'']), "{e}");
            // every '&' starts one of the five entities
            for (i, _) in e.match_indices('&') {
                let rest = &e[i..];
                assert!(
                    ["&amp;", "&lt;", "&gt;", "&quot;", "&apos;"]
                        .iter()
                        .any(|ent| rest.starts_with(ent)),
                    "{e}"
                );
            }
            assert_eq!(unescape(&e), s);
        }
    }

    #[test]
    fn forbidden_control_characters_are_replaced() {
        assert_eq!(escape("a\u{1}b\u{1f}"), "a\u{fffd}b\u{fffd}");
        assert_eq!(escape("\t\n\r"), "\t\n\r");
    }
}
