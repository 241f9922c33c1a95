//! PrusaSlicer's model config (`Metadata/Slic3r_PE_model.config`) for objects written as
//! parts: one `<volume>` per part, each with its triangle range and name, and reading those
//! ranges back.

use super::{Settings, Volume, indent_at, settings_body};
use crate::io::threemf::ThreeMfError;
use crate::io::threemf::project::{PRUSA_CONFIG, set_attribute};
use crate::io::threemf::xml;
use quick_xml::events::Event;
use std::ops::Range;

/// PrusaSlicer's model config with the volumes of each object in `objects` rewritten: its
/// id, and for each of its `<volume>` elements in turn the volumes it becomes (their names,
/// first and last triangles, extruders). A volume element past the plan stays as it was.
pub(crate) fn split_volumes(
    config: &[u8],
    objects: &[(u32, Vec<Vec<Volume>>)],
) -> Result<Vec<u8>, ThreeMfError> {
    let xt = xml::utf8(PRUSA_CONFIG, config)?;
    let text = xt.text;
    let mut reader = xml::reader(text);
    // The object being read, its plan, and how many of its volumes came before.
    let mut object: Option<(&[Vec<Volume>], usize)> = None;
    let mut depth = 0usize;
    // The volume being read: what it becomes, where it starts, and its depth.
    let mut open: Option<(&[Volume], usize, usize)> = None;
    let mut edits: Vec<(Range<usize>, String)> = Vec::new();
    loop {
        let (event, before, after) = xml::spanned_event(&mut reader, PRUSA_CONFIG, text)?;
        let local = |e: &quick_xml::events::BytesStart| e.local_name().as_ref().to_owned();
        let planned = |e: &quick_xml::events::BytesStart| {
            let id = e
                .attributes()
                .flatten()
                .find(|a| a.key.as_ref() == "id")
                .and_then(|a| a.value.trim().parse::<u32>().ok())?;
            objects
                .iter()
                .find(|(o, _)| *o == id)
                .map(|(_, plan)| (plan.as_slice(), 0))
        };
        match event {
            Event::Start(ref e) => {
                depth += 1;
                if local(e) == "object" {
                    object = planned(e);
                } else if local(e) == "volume"
                    && open.is_none()
                    && let Some(parts) = next_volume(&mut object)
                {
                    open = Some((parts, before, depth));
                }
            }
            Event::Empty(ref e) => {
                if local(e) == "volume"
                    && open.is_none()
                    && let Some(parts) = next_volume(&mut object)
                {
                    edits.push((before..after, volumes_text(text, before..after, parts)));
                }
            }
            Event::End(ref e) => {
                if let Some((parts, start, d)) = open
                    && d == depth
                {
                    edits.push((start..after, volumes_text(text, start..after, parts)));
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

/// What the next volume of the object being read (its plan, and how many of its volumes came
/// before) becomes, if the plan says.
fn next_volume<'p>(object: &mut Option<(&'p [Vec<Volume>], usize)>) -> Option<&'p [Volume]> {
    let (plan, seen) = object.as_mut()?;
    *seen += 1;
    plan.get(*seen - 1).map(Vec::as_slice)
}

/// A volume of a PrusaSlicer object, as its config gives it.
#[derive(Clone, Debug, Default)]
pub(crate) struct PrusaVolume {
    /// Its metadata `name`.
    pub name: Option<String>,
    /// Its first triangle in the object's mesh.
    pub first: usize,
    /// Its last triangle.
    pub last: usize,
    /// Its metadata `volume_type` (`ModelPart`, `ParameterModifier`, …).
    pub volume_type: Option<String>,
}

/// The volumes PrusaSlicer's config gives object `id` (those with a triangle range), in
/// order.
pub(crate) fn prusa_volume_ranges(
    config: &[u8],
    id: u32,
) -> Result<Vec<PrusaVolume>, ThreeMfError> {
    let xt = xml::utf8(PRUSA_CONFIG, config)?;
    let mut reader = xml::reader(xt.text);
    let mut in_object = false;
    let mut out: Vec<PrusaVolume> = Vec::new();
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
                            out.push(PrusaVolume {
                                first,
                                last,
                                ..PrusaVolume::default()
                            });
                            in_volume = !empty;
                        }
                    }
                    "metadata" if in_volume => {
                        let value = attribute(e, "value");
                        if let Some(last) = out.last_mut() {
                            match attribute(e, "key").as_deref() {
                                Some("name") => last.name = value,
                                Some("volume_type") => last.volume_type = value,
                                _ => {}
                            }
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
    // A volume without children (`<volume …/>`) is opened so that it can take some.
    let (open_tag, body) = match element[..tag_end].strip_suffix("/>") {
        Some(start) => (
            format!("{}>", start.trim_end()),
            format!("\n{indent}</volume>"),
        ),
        None => (element[..tag_end].to_owned(), element[tag_end..].to_owned()),
    };
    let mut out = Vec::with_capacity(parts.len());
    for (k, part) in parts.iter().enumerate() {
        let mut tag = open_tag.clone();
        for (attribute, value) in [("firstid", part.first), ("lastid", part.last)] {
            if let Some(t) = set_attribute(&tag, attribute, &value.to_string()) {
                tag = t;
            }
        }
        let settings = Settings {
            name: part.name.as_deref(),
            extruder: part.extruder,
            copy: k > 0,
            type_attribute: "type=\"volume\" ",
        };
        let body = settings_body(&body, &settings, indent);
        out.push(format!("{tag}{body}"));
    }
    out.join(&format!("\n{indent}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::num::NonZeroU32;

    fn volume(name: &str, first: usize, last: usize) -> Volume {
        Volume {
            name: Some(name.to_owned()),
            first,
            last,
            extruder: None,
        }
    }

    #[test]
    fn a_volume_becomes_one_per_part_and_copies_drop_their_source() {
        let config = "<config>\n <object id=\"1\">\n  <volume firstid=\"0\" lastid=\"11\">\n   \
                      <metadata type=\"volume\" key=\"name\" value=\"cube\"/>\n   \
                      <metadata type=\"volume\" key=\"source_file\" value=\"cube.stl\"/>\n  \
                      </volume>\n </object>\n</config>\n";
        let parts = [volume("cube base", 0, 9), volume("cube texture", 10, 19)];
        let out = split_volumes(config.as_bytes(), &[(1, vec![parts.to_vec()])]).unwrap();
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
        let out = split_volumes(config.as_bytes(), &[(2, vec![parts.to_vec()])]).unwrap();
        let out = String::from_utf8(out).unwrap();
        assert!(out.contains("<volume firstid=\"2\" lastid=\"3\">\n <metadata type=\"volume\" key=\"name\" value=\"b\"/><mesh"), "{out}");
        assert_eq!(out.matches("<volume ").count(), 2);
    }

    #[test]
    fn the_texture_volume_gets_its_extruder_and_the_base_keeps_its_own() {
        let config = "<config>\n <object id=\"1\">\n  <volume firstid=\"0\" lastid=\"11\">\n   \
                      <metadata type=\"volume\" key=\"name\" value=\"cube\"/>\n   \
                      <metadata type=\"volume\" key=\"extruder\" value=\"3\"/>\n  \
                      </volume>\n </object>\n</config>\n";
        let mut parts = [volume("base", 0, 9), volume("texture", 10, 19)];
        parts[1].extruder = NonZeroU32::new(2);
        let out = split_volumes(config.as_bytes(), &[(1, vec![parts.to_vec()])]).unwrap();
        let out = String::from_utf8(out).unwrap();
        assert_eq!(
            out,
            "<config>\n <object id=\"1\">\n  <volume firstid=\"0\" lastid=\"9\">\n   \
             <metadata type=\"volume\" key=\"name\" value=\"base\"/>\n   \
             <metadata type=\"volume\" key=\"extruder\" value=\"3\"/>\n  \
             </volume>\n  <volume firstid=\"10\" lastid=\"19\">\n   \
             <metadata type=\"volume\" key=\"name\" value=\"texture\"/>\n   \
             <metadata type=\"volume\" key=\"extruder\" value=\"2\"/>\n  \
             </volume>\n </object>\n</config>\n"
        );
    }

    #[test]
    fn an_empty_volume_element_is_opened_to_take_its_settings() {
        let config = "<config>\n <object id=\"4\">\n  <volume firstid=\"0\" lastid=\"3\"/>\n </object>\n</config>";
        let mut parts = [volume("a", 0, 1), volume("b", 2, 3)];
        parts[1].extruder = NonZeroU32::new(5);
        let out = split_volumes(config.as_bytes(), &[(4, vec![parts.to_vec()])]).unwrap();
        let out = String::from_utf8(out).unwrap();
        assert_eq!(
            out,
            "<config>\n <object id=\"4\">\n  <volume firstid=\"0\" lastid=\"1\">\n   \
             <metadata type=\"volume\" key=\"name\" value=\"a\"/>\n  </volume>\n  \
             <volume firstid=\"2\" lastid=\"3\">\n   \
             <metadata type=\"volume\" key=\"name\" value=\"b\"/>\n   \
             <metadata type=\"volume\" key=\"extruder\" value=\"5\"/>\n  </volume>\n \
             </object>\n</config>"
        );
    }
}
