//! tabby's own metadata in a package written back: `tabby:*` entries of the start part's
//! `<model>` replaced by new ones, and the `tabby` namespace declared on it.
//!
//! Like the mesh splice, this edits bytes: the `<model>` start tag gains the namespace
//! declaration if it lacks it, the new `<metadata>` elements go right after that tag, and the
//! old `tabby:*` metadata elements (from an earlier run) are cut out, so a part textured twice
//! does not name the same metadata twice. Everything else keeps its bytes.

use super::writer::{METADATA_NAMESPACE, METADATA_PREFIX};
use super::{ThreeMfError, xml};
use quick_xml::events::Event;

/// `text` (the start part) with `entries` (`key`, `value`) as its `tabby:key` metadata.
///
/// # Errors
/// XML errors if the part is malformed (it was read once, so only a bug gets here).
pub fn stamp(part: &str, text: &str, entries: &[(String, String)]) -> Result<String, ThreeMfError> {
    let mut reader = xml::reader(text);
    let mut depth = 0usize;
    let mut model_tag: Option<(usize, usize, bool)> = None;
    let mut cut: Vec<(usize, usize)> = Vec::new();
    let mut open_meta: Option<usize> = None;
    let prefix = format!("{METADATA_PREFIX}:");
    loop {
        let (event, before, after) = xml::spanned_event(&mut reader, part, text)?;
        match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let local = e.local_name();
                if depth == 0 && local.as_ref() == "model" {
                    let declared = e
                        .attributes()
                        .flatten()
                        .any(|a| a.key.as_ref() == format!("xmlns:{METADATA_PREFIX}"));
                    model_tag = Some((before, after, declared));
                } else if depth == 1 && local.as_ref() == "metadata" {
                    let ours = e
                        .attributes()
                        .flatten()
                        .any(|a| a.key.as_ref() == "name" && a.value.starts_with(prefix.as_str()));
                    if ours {
                        if matches!(event, Event::Empty(_)) {
                            cut.push((before, after));
                        } else {
                            open_meta = Some(before);
                        }
                    }
                }
                if matches!(event, Event::Start(_)) {
                    depth += 1;
                }
            }
            Event::End(_) => {
                depth = depth.saturating_sub(1);
                if depth == 1
                    && let Some(start) = open_meta.take()
                {
                    cut.push((start, after));
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    let Some((tag_start, tag_end, declared)) = model_tag else {
        return Ok(text.to_owned());
    };
    let mut tag = text[tag_start..tag_end].to_owned();
    if !declared {
        let close = tag.len() - 1;
        tag.insert_str(
            close,
            &format!(" xmlns:{METADATA_PREFIX}=\"{METADATA_NAMESPACE}\""),
        );
    }
    let mut out = String::with_capacity(text.len() + 256);
    out.push_str(&text[..tag_start]);
    out.push_str(&tag);
    for (key, value) in entries {
        out.push_str(&format!(
            "\n <metadata name=\"{prefix}{}\">{}</metadata>",
            xml::escape(key),
            xml::escape(value)
        ));
    }
    let mut done = tag_end;
    for (a, b) in cut {
        out.push_str(&text[done..a]);
        done = b;
    }
    out.push_str(&text[done..]);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn old_entries_are_replaced_and_the_namespace_declared_once() {
        let text = concat!(
            "<?xml version=\"1.0\"?>\n<model unit=\"millimeter\" xmlns=\"http://schemas.microsoft.com/3dmanufacturing/core/2015/02\">\n",
            " <metadata name=\"Title\">t</metadata>\n <resources/>\n <build/>\n</model>\n"
        );
        let entries = vec![("version".to_owned(), "1.2".to_owned())];
        let once = stamp("/3D/3dmodel.model", text, &entries).unwrap();
        assert!(once.contains("xmlns:tabby=\"urn:tabby:3mf:2026\""));
        assert!(once.contains("<metadata name=\"tabby:version\">1.2</metadata>"));
        assert!(once.contains("<metadata name=\"Title\">t</metadata>"));
        let twice = stamp("/3D/3dmodel.model", &once, &entries).unwrap();
        assert_eq!(twice.matches("tabby:version").count(), 1, "{twice}");
        assert_eq!(twice.matches("xmlns:tabby").count(), 1);
    }
}
