//! PrusaSlicer's model config (`Metadata/Slic3r_PE_model.config`) for objects written as
//! parts: one `<volume>` per part, each with its triangle range and name, and reading those
//! ranges back.

use super::{Volume, indent_at};
use crate::io::threemf::ThreeMfError;
use crate::io::threemf::project::{PRUSA_CONFIG, set_attribute};
use crate::io::threemf::xml;
use quick_xml::events::Event;
use std::ops::Range;

/// PrusaSlicer's model config with the one `<volume>` of each object in `objects` (its id
/// and its parts' names, first and last triangles) made into one volume per part.
pub(crate) fn split_volumes(
    config: &[u8],
    objects: &[(u32, &[Volume])],
) -> Result<Vec<u8>, ThreeMfError> {
    let xt = xml::utf8(PRUSA_CONFIG, config)?;
    let text = xt.text;
    let mut reader = xml::reader(text);
    let mut object: Option<u32> = None;
    let mut depth = 0usize;
    // The volume being read: its object, where it starts, and its depth.
    let mut open: Option<(u32, usize, usize)> = None;
    let mut edits: Vec<(Range<usize>, String)> = Vec::new();
    loop {
        let before = reader.buffer_position() as usize;
        let event = reader
            .read_event()
            .map_err(|e| xml::xml_error(PRUSA_CONFIG, text, reader.error_position(), e))?;
        let after = reader.buffer_position() as usize;
        let local = |e: &quick_xml::events::BytesStart| e.local_name().as_ref().to_owned();
        let id_of = |e: &quick_xml::events::BytesStart| {
            e.attributes()
                .flatten()
                .find(|a| a.key.as_ref() == "id")
                .and_then(|a| a.value.trim().parse::<u32>().ok())
        };
        match event {
            Event::Start(ref e) => {
                depth += 1;
                if local(e) == "object" {
                    object = id_of(e);
                } else if local(e) == "volume"
                    && let Some(id) = object
                    && open.is_none()
                    && objects.iter().any(|(o, _)| *o == id)
                {
                    open = Some((id, before, depth));
                }
            }
            Event::Empty(ref e) => {
                if local(e) == "volume"
                    && let Some(id) = object
                    && open.is_none()
                    && let Some((_, parts)) = objects.iter().find(|(o, _)| *o == id)
                {
                    edits.push((before..after, volumes_text(text, before..after, parts)));
                }
            }
            Event::End(ref e) => {
                if let Some((id, start, d)) = open
                    && d == depth
                {
                    if let Some((_, parts)) = objects.iter().find(|(o, _)| *o == id) {
                        edits.push((start..after, volumes_text(text, start..after, parts)));
                    }
                    open = None;
                }
                if e.local_name().as_ref() == "object" {
                    object = None;
                }
                depth = depth.saturating_sub(1);
            }
            Event::Eof => break,
            _ => {}
        }
    }
    Ok(xml::splice(config, &xt, edits))
}

/// The volumes PrusaSlicer's config gives object `id`: name, first and last triangle.
pub(crate) fn prusa_volume_ranges(
    config: &[u8],
    id: u32,
) -> Result<Vec<(Option<String>, usize, usize)>, ThreeMfError> {
    let xt = xml::utf8(PRUSA_CONFIG, config)?;
    let mut reader = xml::reader(xt.text);
    let mut in_object = false;
    let mut out: Vec<(Option<String>, usize, usize)> = Vec::new();
    let mut in_volume = false;
    loop {
        let event = reader
            .read_event()
            .map_err(|e| xml::xml_error(PRUSA_CONFIG, xt.text, reader.error_position(), e))?;
        let attribute = |e: &quick_xml::events::BytesStart, name: &str| {
            e.attributes()
                .flatten()
                .find(|a| a.key.as_ref() == name)
                .and_then(|a| xml::unescape(a.value.trim()))
        };
        match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let empty = matches!(event, Event::Empty(_));
                match e.local_name().as_ref() {
                    "object" if !empty => {
                        in_object = attribute(e, "id").and_then(|v| v.parse().ok()) == Some(id);
                    }
                    "volume" if in_object => {
                        let at = |name| attribute(e, name).and_then(|v| v.parse::<usize>().ok());
                        if let (Some(first), Some(last)) = (at("firstid"), at("lastid")) {
                            out.push((None, first, last));
                            in_volume = !empty;
                        }
                    }
                    "metadata" if in_volume => {
                        if attribute(e, "key").as_deref() == Some("name")
                            && let Some(last) = out.last_mut()
                        {
                            last.0 = attribute(e, "value");
                        }
                    }
                    _ => {}
                }
            }
            Event::End(ref e) => match e.local_name().as_ref() {
                "volume" => in_volume = false,
                "object" => in_object = false,
                _ => {}
            },
            Event::Eof => break,
            _ => {}
        }
    }
    Ok(out)
}

/// The `<volume>` element at `range` of `text` repeated once per part.
fn volumes_text(text: &str, range: Range<usize>, parts: &[Volume]) -> String {
    let element = &text[range.clone()];
    let indent = indent_at(text, range.start);
    let tag_end = element.find('>').map_or(element.len(), |i| i + 1);
    let mut out = Vec::with_capacity(parts.len());
    for (k, Volume { name, first, last }) in parts.iter().enumerate() {
        let mut tag = element[..tag_end].to_owned();
        for (attribute, value) in [("firstid", first), ("lastid", last)] {
            if let Some(t) = set_attribute(&tag, attribute, &value.to_string()) {
                tag = t;
            }
        }
        let body = volume_body(&element[tag_end..], name, k > 0, indent);
        out.push(format!("{tag}{body}"));
    }
    out.join(&format!("\n{indent}"))
}

/// A volume's children with its `name` metadata set to `name` (added when missing), and the
/// `source_*` metadata dropped when `copy`.
fn volume_body(body: &str, name: &str, copy: bool, indent: &str) -> String {
    let escaped = xml::escape(name);
    let mut out = String::with_capacity(body.len());
    let mut named = false;
    let mut rest = body;
    while let Some(i) = rest.find("<metadata") {
        let Some(len) = rest[i..].find('>').map(|e| e + 1) else {
            break;
        };
        let tag = &rest[i..i + len];
        let key = attribute_value(tag, "key");
        let mut keep = tag.to_owned();
        if key.as_deref() == Some("name") {
            named = true;
            keep = set_attribute(tag, "value", &escaped).unwrap_or(keep);
        }
        if copy && key.as_deref().is_some_and(|k| k.starts_with("source_")) {
            // Drop the tag and the line it stood on.
            let line = rest[..i].trim_end_matches([' ', '\t']);
            out.push_str(line.strip_suffix('\n').unwrap_or(line));
        } else {
            out.push_str(&rest[..i]);
            out.push_str(&keep);
        }
        rest = &rest[i + len..];
    }
    out.push_str(rest);
    if named || body.is_empty() {
        return out;
    }
    format!("\n{indent} <metadata type=\"volume\" key=\"name\" value=\"{escaped}\"/>{out}")
}

/// The value of attribute `name` in a start tag's text.
fn attribute_value(tag: &str, name: &str) -> Option<String> {
    let (_, value) = super::super::project::find_attribute(tag, name)?;
    xml::unescape(&tag[value])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn volume(name: &str, first: usize, last: usize) -> Volume {
        Volume {
            name: name.to_owned(),
            first,
            last,
        }
    }

    #[test]
    fn a_volume_becomes_one_per_part_and_copies_drop_their_source() {
        let config = "<config>\n <object id=\"1\">\n  <volume firstid=\"0\" lastid=\"11\">\n   \
                      <metadata type=\"volume\" key=\"name\" value=\"cube\"/>\n   \
                      <metadata type=\"volume\" key=\"source_file\" value=\"cube.stl\"/>\n  \
                      </volume>\n </object>\n</config>\n";
        let parts = [volume("cube base", 0, 9), volume("cube texture", 10, 19)];
        let out = split_volumes(config.as_bytes(), &[(1, &parts)]).unwrap();
        let out = String::from_utf8(out).unwrap();
        assert_eq!(
            out,
            "<config>\n <object id=\"1\">\n  <volume firstid=\"0\" lastid=\"9\">\n   \
             <metadata type=\"volume\" key=\"name\" value=\"cube base\"/>\n   \
             <metadata type=\"volume\" key=\"source_file\" value=\"cube.stl\"/>\n  \
             </volume>\n  <volume firstid=\"10\" lastid=\"19\">\n   \
             <metadata type=\"volume\" key=\"name\" value=\"cube texture\"/>\n  \
             </volume>\n </object>\n</config>\n"
        );
    }

    #[test]
    fn a_volume_without_a_name_gets_one() {
        let config = "<config><object id=\"2\"><volume firstid=\"0\" lastid=\"3\">\
                      <mesh edges_fixed=\"0\"/></volume></object></config>";
        let parts = [volume("a", 0, 1), volume("b", 2, 3)];
        let out = split_volumes(config.as_bytes(), &[(2, &parts)]).unwrap();
        let out = String::from_utf8(out).unwrap();
        assert!(out.contains("<volume firstid=\"2\" lastid=\"3\">\n <metadata type=\"volume\" key=\"name\" value=\"b\"/><mesh"), "{out}");
        assert_eq!(out.matches("<volume ").count(), 2);
    }
}
