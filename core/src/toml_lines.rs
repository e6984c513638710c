//! Where in a TOML file an error points: the one place that turns the `toml` crate's byte
//! spans and key names into the 1-based line a message names.

use std::io::Read;
use std::ops::Range;

/// Largest TOML file read (bytes): a configuration is a few kB (a simulated directory's
/// `config.toml`, the largest written here, about 3 kB), and the parser holds about 40 bytes
/// of memory per byte of text (640 MB for a 16 MB file of a million keys), so a larger file
/// is refused before it is parsed.
pub const MAX_TOML_BYTES: u64 = 1 << 20;

/// The text of the TOML file `path`, at most [`MAX_TOML_BYTES`].
///
/// # Errors
/// The file's I/O error, or `InvalidData` for a larger file (nothing past the bound is read).
pub fn read(path: &std::path::Path) -> std::io::Result<String> {
    let mut text = String::new();
    std::fs::File::open(path)?
        .take(MAX_TOML_BYTES + 1)
        .read_to_string(&mut text)?;
    if text.len() as u64 > MAX_TOML_BYTES {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "more than {MAX_TOML_BYTES} bytes: larger than any configuration (a few kB); is it the right file?"
            ),
        ));
    }
    Ok(text)
}

/// 1-based line of byte `span.start` in `text` (1 without a span).
pub fn line_of(text: &str, span: Option<Range<usize>>) -> usize {
    span.map(|s| text[..floor_char(text, s.start)].lines().count().max(1))
        .unwrap_or(1)
}

/// The largest char boundary at or before `i` (a span may end inside a character).
fn floor_char(text: &str, i: usize) -> usize {
    let mut i = i.min(text.len());
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// The line of a `toml::de::Error` in the text it was read from.
pub fn line_of_error(text: &str, e: &toml::de::Error) -> usize {
    line_of(text, e.span())
}

/// `path:line: message` for a `toml::de::Error` in `text` read from `path`.
pub fn describe(path: &std::path::Path, text: &str, e: &toml::de::Error) -> String {
    format!(
        "{}:{}: {}",
        path.display(),
        line_of_error(text, e),
        e.message().trim_end()
    )
}

/// 1-based line of the first line of the TOML `text` that assigns `key` (or 1): where an
/// error about that key points.
pub fn find_key_line(text: &str, key: &str) -> usize {
    text.lines()
        .position(|l| assigns(l, key))
        .map(|i| i + 1)
        .unwrap_or(1)
}

/// Does the line assign `key` (`key = …`)?
fn assigns(line: &str, key: &str) -> bool {
    line.trim_start()
        .strip_prefix(key)
        .is_some_and(|r| r.trim_start().starts_with('='))
}

/// The table header (`a.b` of `[a.b]`) and key of the assignment on the line that holds byte
/// `offset` of `text`: what a span in a TOML file written by `toml::to_string` names.
pub fn key_at(text: &str, offset: usize) -> Option<(String, String)> {
    let line = line_of(text, Some(offset..offset));
    let mut table = String::new();
    for (i, l) in text.lines().enumerate() {
        let t = l.trim();
        if let Some(h) = t.strip_prefix('[').and_then(|h| h.strip_suffix(']')) {
            table = h.trim_matches(|c| c == '[' || c == ']').trim().to_string();
        }
        if i + 1 == line {
            let key = t.split('=').next()?.trim();
            return (!key.is_empty() && t.contains('=')).then(|| (table, key.to_string()));
        }
    }
    None
}

/// 1-based line in `text` that assigns `key` inside table `table` (`""`: the top level),
/// whether as `[table]` then `key = …` or as a dotted `table.key = …`; `None` when no line
/// does.
pub fn find_key_in_table(text: &str, table: &str, key: &str) -> Option<usize> {
    let dotted = if table.is_empty() {
        key.to_string()
    } else {
        format!("{table}.{key}")
    };
    let mut current = String::new();
    for (i, l) in text.lines().enumerate() {
        let t = l.trim();
        if let Some(h) = t.strip_prefix('[').and_then(|h| h.strip_suffix(']')) {
            current = h.trim_matches(|c| c == '[' || c == ']').trim().to_string();
            continue;
        }
        let full = if current.is_empty() {
            dotted.clone()
        } else {
            // Keys under [current] are relative to it.
            dotted
                .strip_prefix(&format!("{current}."))
                .map(str::to_string)
                .unwrap_or_default()
        };
        if !full.is_empty() && assigns(t, &full) {
            return Some(i + 1);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_of_spans_and_keys() {
        let text = "a = 1\n[detector]\nwindow = 3.5\n";
        assert_eq!(line_of(text, Some(0..1)), 1);
        let at = text.find("3.5").unwrap();
        assert_eq!(line_of(text, Some(at..at + 3)), 3);
        assert_eq!(line_of(text, None), 1);
        assert_eq!(
            key_at(text, at),
            Some(("detector".to_string(), "window".to_string()))
        );
        assert_eq!(find_key_in_table(text, "detector", "window"), Some(3));
        assert_eq!(
            find_key_in_table("detector.window = 2\n", "detector", "window"),
            Some(1)
        );
        assert_eq!(find_key_in_table(text, "", "a"), Some(1));
        assert_eq!(find_key_in_table(text, "filter", "window"), None);
        assert_eq!(find_key_line(text, "window"), 3);
        // A span inside a multi-byte character does not panic.
        assert_eq!(line_of("é\nx", Some(1..2)), 1);
    }
}
