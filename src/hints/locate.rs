//! Where each value of a JSON text sits: a map from JSON pointers (RFC 6901) to line and column.
//!
//! serde_json reports line and column for syntax errors only; a [`serde_json::Value`] forgets
//! where its parts came from. So the hints reader parses twice: serde_json builds the `Value`
//! (and rejects malformed text with its own position), then this scanner walks the same text
//! and records, for every object member and array element, the position of its key (for
//! members) and of its value. Semantic errors found on the `Value` look their pointer up here.
//!
//! The scanner is a small recursive-descent walk over the bytes that follows the JSON grammar
//! only as far as needed to find value boundaries; it runs after serde_json has accepted the
//! text, so it never needs to diagnose bad syntax, but it is written so that it cannot panic
//! or loop on any input (it stops and returns what it found). It also finds duplicate keys,
//! which serde_json silently resolves to the last one.
//!
//! Complexity: O(n) time in the length of the text, and O(number of values) memory. Nesting
//! depth is bounded by serde_json's own recursion limit (128), which runs first.

use std::collections::HashMap;

/// A position in the text: 1-based line and column (the column counts characters).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Position {
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters.
    pub column: usize,
}

/// The positions of a value and, for an object member, of its key.
#[derive(Clone, Copy, Debug)]
struct Span {
    key: Option<usize>,
    value: usize,
}

/// Pointer-to-position map of one JSON text.
#[derive(Debug)]
pub struct Locations {
    spans: HashMap<String, Span>,
    /// Byte offsets at which each line starts.
    line_starts: Vec<usize>,
    text: String,
    /// The first key that appears twice in one object: its pointer and the byte offset of
    /// the second occurrence.
    duplicate: Option<(String, usize)>,
}

impl Locations {
    /// Scans `text`, which serde_json has already accepted.
    pub fn scan(text: &str) -> Locations {
        let mut line_starts = vec![0];
        line_starts.extend(
            text.bytes()
                .enumerate()
                .filter(|&(_, b)| b == b'\n')
                .map(|(i, _)| i + 1),
        );
        let mut scanner = Scanner {
            bytes: text.as_bytes(),
            at: 0,
            spans: HashMap::new(),
            duplicate: None,
        };
        scanner.value(String::new(), None);
        Locations {
            spans: scanner.spans,
            line_starts,
            text: text.to_owned(),
            duplicate: scanner.duplicate,
        }
    }

    /// The first duplicated key, as the pointer of the member and its second position.
    pub fn duplicate(&self) -> Option<(String, Position)> {
        self.duplicate
            .as_ref()
            .map(|(p, at)| (p.clone(), self.position(*at)))
    }

    /// Where the value at `pointer` starts; for a pointer that is not in the text, where the
    /// closest enclosing value starts.
    pub fn value(&self, pointer: &str) -> Position {
        self.find(pointer, false)
    }

    /// Where the key of the member at `pointer` starts (its value's position for an array
    /// element or the root).
    pub fn key(&self, pointer: &str) -> Position {
        self.find(pointer, true)
    }

    fn find(&self, pointer: &str, key: bool) -> Position {
        let mut p = pointer;
        loop {
            if let Some(span) = self.spans.get(p) {
                let at = if key {
                    span.key.unwrap_or(span.value)
                } else {
                    span.value
                };
                return self.position(at);
            }
            match p.rfind('/') {
                Some(i) => p = &p[..i],
                None => return Position { line: 1, column: 1 },
            }
        }
    }

    fn position(&self, offset: usize) -> Position {
        let line = self.line_starts.partition_point(|&s| s <= offset).max(1);
        let start = self.line_starts[line - 1];
        let column = self
            .text
            .get(start..offset)
            .map_or(offset - start, |s| s.chars().count())
            + 1;
        Position { line, column }
    }
}

/// Escapes one reference token of a JSON pointer.
pub fn escape_token(token: &str) -> String {
    token.replace('~', "~0").replace('/', "~1")
}

struct Scanner<'a> {
    bytes: &'a [u8],
    at: usize,
    spans: HashMap<String, Span>,
    duplicate: Option<(String, usize)>,
}

impl Scanner<'_> {
    fn peek(&self) -> Option<u8> {
        self.bytes.get(self.at).copied()
    }

    fn skip_whitespace(&mut self) {
        while matches!(self.peek(), Some(b' ' | b'\t' | b'\n' | b'\r')) {
            self.at += 1;
        }
    }

    /// Scans one value whose pointer is `pointer`, recording it and its children.
    fn value(&mut self, pointer: String, key: Option<usize>) {
        self.skip_whitespace();
        let start = self.at;
        match self.peek() {
            Some(b'{') => {
                self.at += 1;
                self.object(&pointer);
            }
            Some(b'[') => {
                self.at += 1;
                self.array(&pointer);
            }
            Some(b'"') => {
                self.string();
            }
            Some(_) => {
                // A number, true, false or null: runs to the next delimiter.
                while let Some(b) = self.peek() {
                    if matches!(b, b',' | b']' | b'}' | b' ' | b'\t' | b'\n' | b'\r') {
                        break;
                    }
                    self.at += 1;
                }
            }
            None => return,
        }
        self.spans.insert(pointer, Span { key, value: start });
    }

    fn object(&mut self, pointer: &str) {
        let mut seen = std::collections::HashSet::new();
        loop {
            self.skip_whitespace();
            match self.peek() {
                Some(b'}') => {
                    self.at += 1;
                    return;
                }
                Some(b',') => self.at += 1,
                Some(b'"') => {
                    let key_at = self.at;
                    let Some(name) = self.string() else { return };
                    let child = format!("{pointer}/{}", escape_token(&name));
                    if !seen.insert(name) && self.duplicate.is_none() {
                        self.duplicate = Some((child.clone(), key_at));
                    }
                    self.skip_whitespace();
                    if self.peek() != Some(b':') {
                        return;
                    }
                    self.at += 1;
                    let before = self.at;
                    self.value(child, Some(key_at));
                    if self.at == before {
                        return;
                    }
                }
                _ => return,
            }
        }
    }

    fn array(&mut self, pointer: &str) {
        let mut index = 0usize;
        loop {
            self.skip_whitespace();
            match self.peek() {
                Some(b']') => {
                    self.at += 1;
                    return;
                }
                Some(b',') => self.at += 1,
                Some(_) => {
                    let before = self.at;
                    self.value(format!("{pointer}/{index}"), None);
                    index += 1;
                    if self.at == before {
                        return;
                    }
                }
                None => return,
            }
        }
    }

    /// Scans a string starting at its opening quote; returns its decoded text (escapes other
    /// than `\"`, `\\` and `\/` are decoded through serde_json, which handles `\u` pairs).
    fn string(&mut self) -> Option<String> {
        let start = self.at;
        self.at += 1;
        let mut escaped = false;
        while let Some(b) = self.peek() {
            self.at += 1;
            if escaped {
                escaped = false;
            } else if b == b'\\' {
                escaped = true;
            } else if b == b'"' {
                let raw = self.bytes.get(start..self.at)?;
                return serde_json::from_slice::<String>(raw).ok();
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_of_nested_values_and_keys() {
        let text = "{\n  \"a\": [1, {\"b~/\": true}],\n  \"c\": \"x\"\n}";
        let l = Locations::scan(text);
        assert_eq!(l.value(""), Position { line: 1, column: 1 });
        assert_eq!(l.key("/a"), Position { line: 2, column: 3 });
        assert_eq!(l.value("/a"), Position { line: 2, column: 8 });
        assert_eq!(l.value("/a/0"), Position { line: 2, column: 9 });
        assert_eq!(
            l.key("/a/1/b~0~1"),
            Position {
                line: 2,
                column: 13
            }
        );
        assert_eq!(l.value("/c"), Position { line: 3, column: 8 });
        // A pointer that is not in the text falls back to its closest ancestor.
        assert_eq!(
            l.value("/a/1/zz"),
            Position {
                line: 2,
                column: 12
            }
        );
        assert!(l.duplicate().is_none());
    }

    #[test]
    fn columns_count_characters_not_bytes() {
        let text = "{\"é\": 1, \"x\": 2}";
        let l = Locations::scan(text);
        assert_eq!(l.value("/x").column, 15);
    }

    #[test]
    fn finds_duplicate_keys() {
        let l = Locations::scan("{\"a\": {\"k\": 1,\n \"k\": 2}}");
        let (pointer, at) = l.duplicate().expect("duplicate");
        assert_eq!(pointer, "/a/k");
        assert_eq!(at, Position { line: 2, column: 2 });
    }

    #[test]
    fn never_panics_on_truncated_text() {
        for text in ["{", "[1,", "{\"a\"", "{\"a\":", "\"abc", "[{]", "{\"a\" 1}"] {
            let l = Locations::scan(text);
            let _ = l.value("/a/0");
        }
    }
}
