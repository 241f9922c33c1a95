//! XML helpers shared by the 3MF parts: the prolog rules of core §2.3.2 (UTF-8 only, no
//! DOCTYPE), positions, attribute checks, number parsing, and escaping for the writers.

use super::{ThreeMfError, XmlPos};
use quick_xml::NsReader;
use quick_xml::events::BytesStart;
use quick_xml::events::attributes::Attribute;
use quick_xml::name::ResolveResult;

/// The XML namespace (`xml:` prefix).
pub const XML_NS: &str = "http://www.w3.org/XML/1998/namespace";
/// The XML Schema instance namespace, forbidden in 3MF (core §2.3.2 rule 4).
pub const XSI_NS: &str = "http://www.w3.org/2001/XMLSchema-instance";

/// An XML part's text after the UTF-8 checks, with the byte offset of the text in the part.
pub struct XmlText<'a> {
    /// The text, without a byte order mark.
    pub text: &'a str,
    /// How many bytes the byte order mark took (0 or 3).
    pub bom: usize,
}

/// Checks that `bytes` are UTF-8 (core §2.3.2) and strips a byte order mark.
pub fn utf8<'a>(part: &str, bytes: &'a [u8]) -> Result<XmlText<'a>, ThreeMfError> {
    let bom = if bytes.starts_with(&[0xEF, 0xBB, 0xBF]) {
        3
    } else {
        0
    };
    match std::str::from_utf8(&bytes[bom..]) {
        Ok(text) => Ok(XmlText { text, bom }),
        Err(e) => Err(ThreeMfError::InvalidUtf8 {
            part: part.to_owned(),
            offset: bom + e.valid_up_to(),
        }),
    }
}

/// The part whose text is `xt` (read from `bytes`) with each `(range, replacement)` of the text
/// replaced, its byte order mark kept. The ranges must not overlap; their order does not matter.
pub fn splice<R: AsRef<[u8]>>(
    bytes: &[u8],
    xt: &XmlText<'_>,
    mut edits: Vec<(std::ops::Range<usize>, R)>,
) -> Vec<u8> {
    edits.sort_by_key(|(range, _)| (range.start, range.end));
    let text = xt.text.as_bytes();
    let mut out = bytes[..xt.bom].to_vec();
    let mut done = 0;
    for (range, replacement) in edits {
        out.extend_from_slice(&text[done..range.start]);
        out.extend_from_slice(replacement.as_ref());
        done = range.end;
    }
    out.extend_from_slice(&text[done..]);
    out
}

/// The line and column of byte `offset` in `text`.
pub fn pos(text: &str, offset: u64) -> XmlPos {
    let offset = (offset as usize).min(text.len());
    let before = &text.as_bytes()[..offset];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let line_start = before
        .iter()
        .rposition(|&b| b == b'\n')
        .map_or(0, |i| i + 1);
    XmlPos {
        line: line as u32,
        column: (offset - line_start + 1) as u32,
    }
}

/// A reader over a part's text with the settings every 3MF part uses.
pub fn reader(text: &str) -> NsReader<&[u8]> {
    let mut r = NsReader::from_reader(text.as_bytes());
    let c = r.config_mut();
    c.check_end_names = true;
    c.expand_empty_elements = false;
    c.trim_text(false);
    r
}

/// The next event of `reader` over `text` (the part `part`), with the byte offsets where it
/// starts and ends, for splicing edits into the text.
///
/// # Errors
/// [`ThreeMfError::Xml`] where the XML is malformed.
pub fn spanned_event<'a>(
    reader: &mut NsReader<&'a [u8]>,
    part: &str,
    text: &str,
) -> Result<(quick_xml::events::Event<'a>, usize, usize), ThreeMfError> {
    let before = reader.buffer_position() as usize;
    let event = reader
        .read_event()
        .map_err(|e| xml_error(part, text, reader.error_position(), e))?;
    Ok((event, before, reader.buffer_position() as usize))
}

/// The error for a quick-xml failure at the reader's position.
pub fn xml_error(part: &str, text: &str, at: u64, e: impl std::fmt::Display) -> ThreeMfError {
    ThreeMfError::Xml {
        part: part.to_owned(),
        at: pos(text, at),
        reason: e.to_string(),
    }
}

/// Checks an XML declaration's encoding (core §2.3.2 rule 1).
pub fn check_decl(
    part: &str,
    text: &str,
    at: u64,
    decl: &quick_xml::events::BytesDecl<'_>,
) -> Result<(), ThreeMfError> {
    match decl.encoding() {
        None => Ok(()),
        Some(Ok(enc)) if enc.eq_ignore_ascii_case("utf-8") => Ok(()),
        Some(Ok(enc)) => Err(ThreeMfError::NotUtf8Encoding {
            part: part.to_owned(),
            encoding: enc.into_owned(),
        }),
        Some(Err(e)) => Err(xml_error(part, text, at, e)),
    }
}

/// An element's attribute as read: its local name, namespace (None when unprefixed) and value.
pub struct Attr<'a> {
    /// The local name.
    pub local: String,
    /// The namespace of a prefixed attribute.
    pub ns: Option<String>,
    /// The raw (still escaped) value.
    pub raw: std::borrow::Cow<'a, str>,
}

/// The attributes of `e`, with namespace declarations dropped, checked against the rules that
/// hold everywhere in 3MF: every prefix declared, no `xml:space`, no `xsi:` attribute.
pub fn attributes<'a>(
    part: &str,
    text: &str,
    at: u64,
    reader: &NsReader<&[u8]>,
    e: &'a BytesStart<'a>,
) -> Result<Vec<Attr<'a>>, ThreeMfError> {
    let mut out = Vec::new();
    for a in e.attributes() {
        let a: Attribute<'a> = a.map_err(|err| xml_error(part, text, at, err))?;
        let key = a.key;
        if key.as_namespace_binding().is_some() {
            continue;
        }
        let (ns, local) = reader.resolver().resolve_attribute(key);
        let ns = match ns {
            ResolveResult::Unbound => None,
            ResolveResult::Bound(n) => Some(n.0.to_owned()),
            ResolveResult::Unknown(p) => {
                return Err(ThreeMfError::UndeclaredPrefix {
                    part: part.to_owned(),
                    at: pos(text, at),
                    prefix: p,
                });
            }
        };
        let local = local.as_ref().to_owned();
        let forbidden = match ns.as_deref() {
            Some(XSI_NS) => true,
            Some(XML_NS) => local != "lang",
            _ => false,
        };
        if forbidden {
            return Err(ThreeMfError::ForbiddenAttribute {
                part: part.to_owned(),
                at: pos(text, at),
                name: key.as_ref().to_owned(),
            });
        }
        out.push(Attr {
            local,
            ns,
            raw: a.value,
        });
    }
    Ok(out)
}

/// Unescapes an attribute's raw value (the five predefined entities and character references).
pub fn unescape(raw: &str) -> Option<String> {
    if !raw.contains('&') {
        return Some(raw.to_owned());
    }
    let mut out = String::with_capacity(raw.len());
    let mut rest = raw;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        let after = &rest[i + 1..];
        let end = after.find(';')?;
        let name = &after[..end];
        let c = match name {
            "lt" => '<',
            "gt" => '>',
            "amp" => '&',
            "apos" => '\'',
            "quot" => '"',
            _ => {
                let code = if let Some(hex) = name.strip_prefix("#x") {
                    u32::from_str_radix(hex, 16).ok()?
                } else if let Some(dec) = name.strip_prefix('#') {
                    dec.parse().ok()?
                } else {
                    return None;
                };
                char::from_u32(code)?
            }
        };
        out.push(c);
        rest = &after[end + 1..];
    }
    out.push_str(rest);
    Some(out)
}

/// How a number attribute failed to parse.
pub enum NumberError {
    /// Not a decimal number at all.
    Invalid,
    /// NaN, an infinity, or a value past the range of a double.
    NonFinite,
}

/// Parses an `ST_Number`: an optionally signed decimal with an optional exponent.
pub fn number(raw: &str) -> Result<f64, NumberError> {
    let s = raw.trim_matches(|c: char| c.is_ascii_whitespace());
    let ok_chars = !s.is_empty()
        && s.bytes()
            .all(|b| b.is_ascii_digit() || matches!(b, b'+' | b'-' | b'.' | b'e' | b'E'));
    if !ok_chars {
        let lower = s.to_ascii_lowercase();
        let t = lower.trim_start_matches(['+', '-']);
        return Err(if matches!(t, "nan" | "inf" | "infinity") {
            NumberError::NonFinite
        } else {
            NumberError::Invalid
        });
    }
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(NumberError::NonFinite),
        Err(_) => Err(NumberError::Invalid),
    }
}

/// Parses a non-negative integer index or id (`ST_ResourceIndex`, `ST_ResourceID`), below 2^31.
pub fn index(raw: &str) -> Option<u32> {
    let s = raw.trim_matches(|c: char| c.is_ascii_whitespace());
    if s.is_empty() || !s.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    s.parse::<u32>().ok().filter(|&v| v < (1 << 31))
}

/// Escapes text for an attribute value or element content.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            '\t' => out.push_str("&#9;"),
            c => out.push(c),
        }
    }
    out
}

/// Whether `s` is an XML NCName (a name without a colon), restricted to ASCII.
pub fn is_ncname(s: &str) -> bool {
    let mut bytes = s.bytes();
    matches!(bytes.next(), Some(b) if b.is_ascii_alphabetic() || b == b'_')
        && bytes.all(|b| b.is_ascii_alphanumeric() || matches!(b, b'_' | b'-' | b'.'))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_follow_st_number() {
        assert_eq!(number(" 1.5e3 ").ok(), Some(1500.0));
        assert_eq!(number("-0.25").ok(), Some(-0.25));
        assert!(matches!(number("NaN"), Err(NumberError::NonFinite)));
        assert!(matches!(number("-inf"), Err(NumberError::NonFinite)));
        assert!(matches!(number("1e999"), Err(NumberError::NonFinite)));
        assert!(matches!(number("1,5"), Err(NumberError::Invalid)));
        assert!(matches!(number(""), Err(NumberError::Invalid)));
        assert!(matches!(number("1..2"), Err(NumberError::Invalid)));
    }

    #[test]
    fn indices_are_below_2_pow_31() {
        assert_eq!(index("0"), Some(0));
        assert_eq!(index(" 12 "), Some(12));
        assert_eq!(index("2147483648"), None);
        assert_eq!(index("-1"), None);
        assert_eq!(index("1.0"), None);
    }

    #[test]
    fn unescape_and_escape_round_trip() {
        let s = "a<b>&\"c'\n";
        assert_eq!(unescape(&escape(s)).as_deref(), Some(s));
        assert_eq!(unescape("&#x41;&#66;").as_deref(), Some("AB"));
        assert_eq!(unescape("&nope;"), None);
    }

    #[test]
    fn positions_are_one_based() {
        assert_eq!(pos("ab\ncd", 4), XmlPos { line: 2, column: 2 });
        assert_eq!(pos("ab", 0), XmlPos { line: 1, column: 1 });
    }
}
