//! Markup compatibility (ECMA-376 Part 3, as 3MF core §2.3 uses it): markup from a namespace
//! the reader does not know is refused unless `mc:Ignorable` on it or an ancestor covers it;
//! known extension and slicer markup is ignored; `mc:MustUnderstand` and the `mc:` elements.

use std::io::Write;
use tabby::io::threemf::{self, ThreeMfError};

const CT: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">
<Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>
<Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>
</Types>"#;

const RELS: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships"><Relationship Id="r0" Target="/3D/3dmodel.model" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/></Relationships>"#;

const MC: &str = "http://schemas.openxmlformats.org/markup-compatibility/2006";
const UNKNOWN: &str = "urn:example:unknown";

/// A package holding a tetrahedron; `model_attrs` go on `<model>`, `object_attrs` on
/// `<object>`, `vertices_attrs` on `<vertices>`, `resources` before the object.
fn package(
    model_attrs: &str,
    object_attrs: &str,
    vertices_attrs: &str,
    resources: &str,
) -> Vec<u8> {
    let model = format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<model unit="millimeter" xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02" {model_attrs}>
<resources>{resources}
<object id="1" type="model" {object_attrs}><mesh>
<vertices {vertices_attrs}><vertex x="0" y="0" z="0"/><vertex x="1" y="0" z="0"/><vertex x="0" y="1" z="0"/><vertex x="0" y="0" z="1"/></vertices>
<triangles><triangle v1="0" v2="2" v3="1"/><triangle v1="0" v2="1" v3="3"/><triangle v1="0" v2="3" v3="2"/><triangle v1="1" v2="2" v3="3"/></triangles>
</mesh></object>
</resources>
<build><item objectid="1"/></build>
</model>"#
    );
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for (name, data) in [
        ("[Content_Types].xml", CT.as_bytes()),
        ("_rels/.rels", RELS.as_bytes()),
        ("3D/3dmodel.model", model.as_bytes()),
    ] {
        w.start_file(name, zip::write::SimpleFileOptions::default())
            .unwrap();
        w.write_all(data).unwrap();
    }
    w.finish().unwrap().into_inner()
}

fn opens(bytes: &[u8]) {
    let p = threemf::read(bytes).unwrap_or_else(|e| panic!("refused: {e}"));
    assert!(p.warnings().is_empty(), "{:?}", p.warnings());
    assert_eq!(p.to_model().objects[0].mesh.triangles.len(), 4);
}

fn refused(bytes: &[u8]) -> ThreeMfError {
    match threemf::read(bytes) {
        Ok(_) => panic!("expected a refusal"),
        Err(e) => e,
    }
}

#[test]
fn unknown_attribute_is_refused_with_namespace_element_and_place() {
    let e = refused(&package(
        &format!(r#"xmlns:x="{UNKNOWN}""#),
        "",
        r#"x:extra="1""#,
        "",
    ));
    match &e {
        ThreeMfError::UnknownNamespace {
            part,
            at,
            element,
            attribute,
            namespace,
        } => {
            assert_eq!(part, "/3D/3dmodel.model");
            assert_eq!((at.line, at.column), (5, 1));
            assert_eq!(element, "vertices");
            assert_eq!(attribute.as_deref(), Some("x:extra"));
            assert_eq!(&**namespace, UNKNOWN);
        }
        other => panic!("wrong error: {other}"),
    }
    let text = e.to_string();
    assert!(
        text.contains("5:1") && text.contains(UNKNOWN) && text.contains("x:extra"),
        "{text}"
    );
}

#[test]
fn unknown_element_is_refused() {
    let e = refused(&package(
        &format!(r#"xmlns:x="{UNKNOWN}""#),
        "",
        "",
        r#"<x:gadget id="9"/>"#,
    ));
    assert!(
        matches!(&e, ThreeMfError::UnknownNamespace { element, attribute: None, namespace, at, .. }
            if element == "x:gadget" && &**namespace == UNKNOWN && at.line == 3),
        "{e}"
    );
}

#[test]
fn ignorable_markup_is_skipped_with_its_content() {
    // An ignorable element's content is not checked: an unknown, non-ignorable namespace
    // inside it does not matter, nor does its id (it is not a resource).
    opens(&package(
        &format!(
            r#"xmlns:mc="{MC}" xmlns:x="{UNKNOWN}" xmlns:y="urn:example:other" mc:Ignorable="x""#
        ),
        r#"x:colour="red""#,
        r#"x:extra="1""#,
        r#"<x:gadget id="1"><y:inner y:z="2"/></x:gadget>"#,
    ));
}

#[test]
fn ignorable_scope_is_the_declaring_element_and_its_descendants() {
    // Declared on <object>: covers <vertices> inside it.
    opens(&package(
        &format!(r#"xmlns:mc="{MC}" xmlns:x="{UNKNOWN}""#),
        r#"mc:Ignorable="x" x:colour="red""#,
        r#"x:extra="1""#,
        "",
    ));
    // Declared on a sibling resource: does not reach the object.
    let e = refused(&package(
        &format!(r#"xmlns:mc="{MC}" xmlns:x="{UNKNOWN}""#),
        r#"x:colour="red""#,
        "",
        r##"<basematerials id="5" mc:Ignorable="x" x:note="ok"><base name="a" displaycolor="#FF0000"/></basematerials>"##,
    ));
    assert!(
        matches!(&e, ThreeMfError::UnknownNamespace { element, attribute: Some(a), .. }
            if element == "object" && &**a == "x:colour"),
        "{e}"
    );
}

#[test]
fn ignorable_prefix_must_be_declared() {
    let e = refused(&package(
        &format!(r#"xmlns:mc="{MC}" mc:Ignorable="nope""#),
        "",
        "",
        "",
    ));
    assert!(
        matches!(&e, ThreeMfError::UndeclaredPrefix { prefix, .. } if prefix == "nope"),
        "{e}"
    );
}

#[test]
fn known_extension_and_slicer_markup_is_ignored() {
    opens(&package(
        concat!(
            r#"xmlns:m="http://schemas.microsoft.com/3dmanufacturing/material/2015/02" "#,
            r#"xmlns:slic3rpe="http://schemas.slic3r.org/3mf/2017/06" "#,
            r#"xmlns:BambuStudio="http://schemas.bambulab.com/package/2021" "#,
            r#"xmlns:b="http://schemas.microsoft.com/3dmanufacturing/beamlattice/2017/02""#
        ),
        r#"slic3rpe:source="x" BambuStudio:thing="1""#,
        r#"b:note="1""#,
        r##"<m:colorgroup id="7"><m:color color="#FF0000"/></m:colorgroup>"##,
    ));
}

#[test]
fn must_understand_an_unknown_namespace_is_refused() {
    let e = refused(&package(
        &format!(r#"xmlns:mc="{MC}" xmlns:x="{UNKNOWN}" mc:MustUnderstand="x""#),
        "",
        "",
        "",
    ));
    assert!(
        matches!(&e, ThreeMfError::UnknownNamespace { element, attribute: Some(a), namespace, .. }
            if element == "model" && &**a == "mc:MustUnderstand" && &**namespace == UNKNOWN),
        "{e}"
    );
    // A known one is fine.
    opens(&package(
        &format!(
            r#"xmlns:mc="{MC}" xmlns:p="http://schemas.microsoft.com/3dmanufacturing/production/2015/06" mc:MustUnderstand="p""#
        ),
        "",
        "",
        "",
    ));
}

#[test]
fn alternate_content_is_unsupported_markup() {
    let e = refused(&package(
        &format!(r#"xmlns:mc="{MC}""#),
        "",
        "",
        r#"<mc:AlternateContent><mc:Fallback/></mc:AlternateContent>"#,
    ));
    assert!(
        matches!(&e, ThreeMfError::UnsupportedMarkup { name, at, .. }
            if name == "mc:AlternateContent" && at.line == 3),
        "{e}"
    );
    let e = refused(&package(
        &format!(r#"xmlns:mc="{MC}" mc:Bogus="1""#),
        "",
        "",
        "",
    ));
    assert!(
        matches!(&e, ThreeMfError::UnsupportedMarkup { name, .. } if name == "mc:Bogus"),
        "{e}"
    );
}
