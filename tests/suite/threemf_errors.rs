//! One test per kind of bad 3MF input: each builds a small package in memory that breaks one
//! rule and checks the error variant and its location. Also the reader's geometry rules:
//! transforms, mirrored winding, units and the production extension's multi-part layout.

use std::io::Write;
use tabby::io::Unit;
use tabby::io::threemf::{self, ReadOptions, ThreeMfError};

const CT: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">
<Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>
<Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>
<Default Extension="png" ContentType="image/png"/>
</Types>"#;

fn rels(targets: &[(&str, &str)]) -> String {
    let mut s = String::from(
        r#"<?xml version="1.0" encoding="UTF-8"?><Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">"#,
    );
    for (i, (target, kind)) in targets.iter().enumerate() {
        s.push_str(&format!(
            r#"<Relationship Id="r{i}" Target="{target}" Type="{kind}"/>"#
        ));
    }
    s + "</Relationships>"
}

const MODEL_REL: &str = "http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel";
const THUMB_REL: &str =
    "http://schemas.openxmlformats.org/package/2006/relationships/metadata/thumbnail";
const TICKET_REL: &str = "http://schemas.microsoft.com/3dmanufacturing/2013/01/printticket";

fn zip(entries: &[(&str, &[u8])]) -> Vec<u8> {
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for (name, data) in entries {
        w.start_file(*name, zip::write::SimpleFileOptions::default())
            .unwrap();
        w.write_all(data).unwrap();
    }
    w.finish().unwrap().into_inner()
}

/// A package whose start part is `model`.
fn package(model: &str) -> Vec<u8> {
    let r = rels(&[("/3D/3dmodel.model", MODEL_REL)]);
    zip(&[
        ("[Content_Types].xml", CT.as_bytes()),
        ("_rels/.rels", r.as_bytes()),
        ("3D/3dmodel.model", model.as_bytes()),
    ])
}

const TETRA_VERTICES: &str = r#"<vertices><vertex x="0" y="0" z="0"/><vertex x="1" y="0" z="0"/><vertex x="0" y="1" z="0"/><vertex x="0" y="0" z="1"/></vertices>"#;
const TETRA_TRIANGLES: &str = r#"<triangles><triangle v1="0" v2="2" v3="1"/><triangle v1="0" v2="1" v3="3"/><triangle v1="0" v2="3" v3="2"/><triangle v1="1" v2="2" v3="3"/></triangles>"#;

fn tetra_object(id: u32, extra: &str) -> String {
    format!(r#"<object id="{id}" {extra}><mesh>{TETRA_VERTICES}{TETRA_TRIANGLES}</mesh></object>"#)
}

/// A model with `resources` and `build`, and extra attributes on `<model>`.
fn model(model_attrs: &str, resources: &str, build: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<model unit="millimeter" xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02" {model_attrs}>
<resources>{resources}</resources>
<build>{build}</build>
</model>"#
    )
}

fn tetra_model() -> String {
    model("", &tetra_object(1, ""), r#"<item objectid="1"/>"#)
}

fn err(bytes: &[u8]) -> ThreeMfError {
    match threemf::read(bytes) {
        Ok(_) => panic!("expected a refusal"),
        Err(e) => e,
    }
}

fn model_err(xml: &str) -> ThreeMfError {
    err(&package(xml))
}

#[test]
fn a_valid_tetrahedron_reads() {
    let p = threemf::read(&package(&tetra_model())).unwrap();
    let m = p.to_model();
    assert_eq!(m.objects.len(), 1);
    assert!((m.objects[0].mesh.signed_volume() - 1.0 / 6.0).abs() < 1e-12);
    assert_eq!(m.objects[0].id, Some(1));
}

#[test]
fn not_zip() {
    assert!(matches!(
        err(b"solid cube\nendsolid"),
        ThreeMfError::NotZip { .. }
    ));
}

#[test]
fn duplicate_entry() {
    let r = rels(&[("/3D/3dmodel.model", MODEL_REL)]);
    let m = tetra_model();
    let bytes = zip(&[
        ("[Content_Types].xml", CT.as_bytes()),
        ("_rels/.rels", r.as_bytes()),
        ("3D/3dmodel.model", m.as_bytes()),
        ("3D/3DModel.model", m.as_bytes()),
    ]);
    assert!(matches!(err(&bytes), ThreeMfError::DuplicateEntry { .. }));
}

#[test]
fn entry_too_large_counts_inflated_bytes() {
    // 1 MB of spaces deflates to about a kilobyte: the guard must count what inflates.
    let padded = tetra_model() + &" ".repeat(1 << 20);
    let opts = ReadOptions {
        max_entry_bytes: 64 * 1024,
        ..ReadOptions::DEFAULT
    };
    let e = threemf::read_with(&package(&padded), &opts).unwrap_err();
    assert!(
        matches!(e, ThreeMfError::EntryTooLarge { ref entry, .. } if entry == "3D/3dmodel.model"),
        "{e}"
    );
}

#[test]
fn package_too_large() {
    let opts = ReadOptions {
        max_total_bytes: 1000,
        ..ReadOptions::DEFAULT
    };
    let e = threemf::read_with(&package(&tetra_model()), &opts).unwrap_err();
    assert!(matches!(e, ThreeMfError::PackageTooLarge { .. }), "{e}");
}

#[test]
fn missing_content_types() {
    let r = rels(&[("/3D/3dmodel.model", MODEL_REL)]);
    let m = tetra_model();
    let bytes = zip(&[
        ("_rels/.rels", r.as_bytes()),
        ("3D/3dmodel.model", m.as_bytes()),
    ]);
    assert!(
        matches!(err(&bytes), ThreeMfError::MissingPart { ref part, .. } if part.contains("Content_Types"))
    );
}

#[test]
fn missing_root_rels() {
    let m = tetra_model();
    let bytes = zip(&[
        ("[Content_Types].xml", CT.as_bytes()),
        ("3D/3dmodel.model", m.as_bytes()),
    ]);
    assert!(
        matches!(err(&bytes), ThreeMfError::MissingPart { ref part, .. } if part == "/_rels/.rels")
    );
}

#[test]
fn missing_start_part() {
    let r = rels(&[("/3D/3dmodel.model", MODEL_REL)]);
    let bytes = zip(&[
        ("[Content_Types].xml", CT.as_bytes()),
        ("_rels/.rels", r.as_bytes()),
    ]);
    assert!(
        matches!(err(&bytes), ThreeMfError::MissingPart { ref part, .. } if part == "/3D/3dmodel.model")
    );
}

#[test]
fn missing_content_type() {
    let ct = CT.replace(r#"<Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>"#, "");
    let r = rels(&[("/3D/3dmodel.model", MODEL_REL)]);
    let m = tetra_model();
    let bytes = zip(&[
        ("[Content_Types].xml", ct.as_bytes()),
        ("_rels/.rels", r.as_bytes()),
        ("3D/3dmodel.model", m.as_bytes()),
    ]);
    assert!(matches!(
        err(&bytes),
        ThreeMfError::MissingContentType { .. }
    ));
}

#[test]
fn wrong_content_type() {
    let r = rels(&[("/3D/3dmodel.xml", MODEL_REL)]);
    let m = tetra_model();
    let ct = CT.replace(
        "</Types>",
        r#"<Default Extension="xml" ContentType="application/xml"/></Types>"#,
    );
    let bytes = zip(&[
        ("[Content_Types].xml", ct.as_bytes()),
        ("_rels/.rels", r.as_bytes()),
        ("3D/3dmodel.xml", m.as_bytes()),
    ]);
    assert!(
        matches!(err(&bytes), ThreeMfError::WrongContentType { ref found, .. } if found == "application/xml")
    );
}

#[test]
fn thumbnail_that_is_not_a_png() {
    let r = rels(&[
        ("/3D/3dmodel.model", MODEL_REL),
        ("/Metadata/thumbnail.png", THUMB_REL),
    ]);
    let m = tetra_model();
    let bytes = zip(&[
        ("[Content_Types].xml", CT.as_bytes()),
        ("_rels/.rels", r.as_bytes()),
        ("3D/3dmodel.model", m.as_bytes()),
        ("Metadata/thumbnail.png", b"GIF89a not a png"),
    ]);
    assert!(
        matches!(err(&bytes), ThreeMfError::ContentMismatch { ref part, .. } if part == "/Metadata/thumbnail.png")
    );
}

#[test]
fn missing_thumbnail_is_a_warning() {
    let r = rels(&[
        ("/3D/3dmodel.model", MODEL_REL),
        ("/Metadata/thumbnail.png", THUMB_REL),
    ]);
    let m = tetra_model();
    let bytes = zip(&[
        ("[Content_Types].xml", CT.as_bytes()),
        ("_rels/.rels", r.as_bytes()),
        ("3D/3dmodel.model", m.as_bytes()),
    ]);
    let p = threemf::read(&bytes).unwrap();
    assert!(
        p.to_model()
            .warnings
            .iter()
            .any(|w| w.contains("thumbnail"))
    );
}

#[test]
fn no_start_part() {
    let r = rels(&[]);
    let bytes = zip(&[
        ("[Content_Types].xml", CT.as_bytes()),
        ("_rels/.rels", r.as_bytes()),
    ]);
    assert!(matches!(err(&bytes), ThreeMfError::NoStartPart));
}

#[test]
fn multiple_start_parts() {
    let r = rels(&[("/3D/a.model", MODEL_REL), ("/3D/b.model", MODEL_REL)]);
    let bytes = zip(&[
        ("[Content_Types].xml", CT.as_bytes()),
        ("_rels/.rels", r.as_bytes()),
    ]);
    assert!(matches!(
        err(&bytes),
        ThreeMfError::MultipleStartParts { .. }
    ));
}

#[test]
fn external_target() {
    let r = rels(&[
        ("/3D/3dmodel.model", MODEL_REL),
        ("http://example.com/t.png", THUMB_REL),
    ]);
    let m = tetra_model();
    let bytes = zip(&[
        ("[Content_Types].xml", CT.as_bytes()),
        ("_rels/.rels", r.as_bytes()),
        ("3D/3dmodel.model", m.as_bytes()),
    ]);
    assert!(matches!(err(&bytes), ThreeMfError::ExternalTarget { ref id, .. } if id == "r1"));
}

#[test]
fn multiple_print_tickets() {
    let r = rels(&[("/3D/3dmodel.model", MODEL_REL)]);
    let mr = rels(&[
        ("/3D/Metadata/a.xml", TICKET_REL),
        ("/3D/Metadata/b.xml", TICKET_REL),
    ]);
    let m = tetra_model();
    let bytes = zip(&[
        ("[Content_Types].xml", CT.as_bytes()),
        ("_rels/.rels", r.as_bytes()),
        ("3D/3dmodel.model", m.as_bytes()),
        ("3D/_rels/3dmodel.model.rels", mr.as_bytes()),
        ("3D/Metadata/a.xml", b"<a/>"),
        ("3D/Metadata/b.xml", b"<b/>"),
    ]);
    assert!(matches!(
        err(&bytes),
        ThreeMfError::MultiplePrintTickets { .. }
    ));
}

#[test]
fn invalid_utf8() {
    let mut m = tetra_model().into_bytes();
    m[60] = 0xFF;
    let r = rels(&[("/3D/3dmodel.model", MODEL_REL)]);
    let bytes = zip(&[
        ("[Content_Types].xml", CT.as_bytes()),
        ("_rels/.rels", r.as_bytes()),
        ("3D/3dmodel.model", &m),
    ]);
    assert!(matches!(
        err(&bytes),
        ThreeMfError::InvalidUtf8 { offset: 60, .. }
    ));
}

#[test]
fn not_utf8_encoding() {
    let m = tetra_model().replace("UTF-8", "ISO-8859-1");
    assert!(
        matches!(model_err(&m), ThreeMfError::NotUtf8Encoding { ref encoding, .. } if encoding == "ISO-8859-1")
    );
}

#[test]
fn doctype_is_refused() {
    let m = tetra_model().replace("?>\n", "?>\n<!DOCTYPE model [<!ENTITY a \"aaaa\">]>\n");
    assert!(matches!(model_err(&m), ThreeMfError::Doctype { at, .. } if at.line == 2));
}

#[test]
fn malformed_xml() {
    let m = tetra_model().replace("</build>", "</built>");
    assert!(
        matches!(model_err(&m), ThreeMfError::Xml { at, .. } if at.line == 4),
        "{}",
        model_err(&m)
    );
}

#[test]
fn undeclared_prefix() {
    let m = model(
        "",
        &tetra_object(1, r#"q:thing="1""#),
        r#"<item objectid="1"/>"#,
    );
    assert!(
        matches!(model_err(&m), ThreeMfError::UndeclaredPrefix { ref prefix, .. } if prefix == "q")
    );
}

#[test]
fn forbidden_attribute() {
    let m = model(
        r#"xml:space="preserve""#,
        &tetra_object(1, ""),
        r#"<item objectid="1"/>"#,
    );
    assert!(
        matches!(model_err(&m), ThreeMfError::ForbiddenAttribute { ref name, .. } if name == "xml:space")
    );
    let m = model(
        r#"xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance""#,
        &tetra_object(1, r#"xsi:type="x""#),
        r#"<item objectid="1"/>"#,
    );
    assert!(
        matches!(model_err(&m), ThreeMfError::ForbiddenAttribute { ref name, .. } if name == "xsi:type")
    );
}

#[test]
fn unexpected_element() {
    let m = model(
        "",
        &(tetra_object(1, "") + "<vertex x=\"0\" y=\"0\" z=\"0\"/>"),
        r#"<item objectid="1"/>"#,
    );
    assert!(
        matches!(model_err(&m), ThreeMfError::UnexpectedElement { ref name, ref parent, .. } if name == "vertex" && parent == "resources")
    );
}

#[test]
fn missing_element() {
    let m = model("", r#"<object id="1"></object>"#, r#"<item objectid="1"/>"#);
    assert!(matches!(
        model_err(&m),
        ThreeMfError::MissingElement {
            element: "mesh",
            ..
        }
    ));
}

#[test]
fn missing_attribute() {
    let m = tetra_model().replace(r#"<vertex x="1" y="0" z="0"/>"#, r#"<vertex x="1" y="0"/>"#);
    assert!(matches!(
        model_err(&m),
        ThreeMfError::MissingAttribute { attribute: "z", .. }
    ));
}

#[test]
fn invalid_attribute() {
    let m = tetra_model().replace(r#"unit="millimeter""#, r#"unit="furlong""#);
    assert!(matches!(
        model_err(&m),
        ThreeMfError::InvalidAttribute {
            attribute: "unit",
            ..
        }
    ));
    let m = tetra_model().replace(
        r#"<item objectid="1"/>"#,
        r#"<item objectid="1" transform="1 0 0"/>"#,
    );
    assert!(matches!(
        model_err(&m),
        ThreeMfError::InvalidAttribute {
            attribute: "transform",
            ..
        }
    ));
}

#[test]
fn non_finite_coordinate() {
    let m = tetra_model().replace(
        r#"<vertex x="1" y="0" z="0"/>"#,
        r#"<vertex x="NaN" y="0" z="0"/>"#,
    );
    assert!(matches!(
        model_err(&m),
        ThreeMfError::NonFiniteCoordinate {
            object: 1,
            vertex: 1,
            ..
        }
    ));
    let m = tetra_model().replace(
        r#"<vertex x="1" y="0" z="0"/>"#,
        r#"<vertex x="1e999" y="0" z="0"/>"#,
    );
    assert!(matches!(
        model_err(&m),
        ThreeMfError::NonFiniteCoordinate { .. }
    ));
}

#[test]
fn unsupported_required_extension() {
    let m = model(
        r#"xmlns:b="http://schemas.microsoft.com/3dmanufacturing/beamlattice/2017/02" requiredextensions="b""#,
        &tetra_object(1, ""),
        r#"<item objectid="1"/>"#,
    );
    assert!(
        matches!(model_err(&m), ThreeMfError::UnsupportedExtension { ref prefix, .. } if prefix == "b")
    );
}

#[test]
fn duplicate_resource_id() {
    let m = model(
        "",
        &(tetra_object(1, "") + &tetra_object(1, "")),
        r#"<item objectid="1"/>"#,
    );
    assert!(matches!(
        model_err(&m),
        ThreeMfError::DuplicateResourceId { id: 1, .. }
    ));
}

#[test]
fn duplicate_metadata() {
    let m = tetra_model().replace(
        "<resources>",
        r#"<metadata name="Title">a</metadata><metadata name="Title">b</metadata><resources>"#,
    );
    assert!(
        matches!(model_err(&m), ThreeMfError::DuplicateMetadata { ref name, .. } if name == "Title")
    );
}

#[test]
fn index_out_of_range() {
    let m = tetra_model().replace(
        r#"<triangle v1="1" v2="2" v3="3"/>"#,
        r#"<triangle v1="1" v2="2" v3="9"/>"#,
    );
    assert!(matches!(
        model_err(&m),
        ThreeMfError::IndexOutOfRange {
            object: 1,
            triangle: 3,
            index: 9,
            vertices: 4,
            ..
        }
    ));
}

#[test]
fn degenerate_triangle() {
    let m = tetra_model().replace(
        r#"<triangle v1="1" v2="2" v3="3"/>"#,
        r#"<triangle v1="1" v2="2" v3="2"/>"#,
    );
    assert!(matches!(
        model_err(&m),
        ThreeMfError::DegenerateTriangle {
            object: 1,
            triangle: 3,
            ..
        }
    ));
}

#[test]
fn empty_mesh() {
    let m = model(
        "",
        r#"<object id="1"><mesh><vertices/><triangles/></mesh></object>"#,
        r#"<item objectid="1"/>"#,
    );
    assert!(matches!(
        model_err(&m),
        ThreeMfError::EmptyMesh {
            object: 1,
            triangles: 0,
            ..
        }
    ));
}

#[test]
fn missing_reference() {
    let m = model("", &tetra_object(1, ""), r#"<item objectid="2"/>"#);
    assert!(
        matches!(model_err(&m), ThreeMfError::MissingReference { id: 2, at, .. } if at.line == 4)
    );
    let m = model(
        "",
        &tetra_object(1, r#"pid="5""#),
        r#"<item objectid="1"/>"#,
    );
    assert!(matches!(
        model_err(&m),
        ThreeMfError::MissingReference {
            what: "pid",
            id: 5,
            ..
        }
    ));
}

#[test]
fn pindex_without_pid() {
    let m = model(
        "",
        &tetra_object(1, r#"pindex="0""#),
        r#"<item objectid="1"/>"#,
    );
    assert!(matches!(
        model_err(&m),
        ThreeMfError::PindexWithoutPid { object: 1, .. }
    ));
}

#[test]
fn property_index_out_of_range() {
    let mats =
        r##"<basematerials id="2"><base name="PLA" displaycolor="#FF0000"/></basematerials>"##;
    let m = model(
        "",
        &(mats.to_owned() + &tetra_object(1, r#"pid="2" pindex="1""#)),
        r#"<item objectid="1"/>"#,
    );
    assert!(matches!(
        model_err(&m),
        ThreeMfError::PropertyIndexOutOfRange {
            pid: 2,
            index: 1,
            count: 1,
            ..
        }
    ));
}

#[test]
fn component_cycle() {
    let objects = r#"<object id="2"><components><component objectid="3"/></components></object><object id="3"><components><component objectid="2"/></components></object>"#;
    let m = model(
        "",
        &(tetra_object(1, "") + objects),
        r#"<item objectid="2"/>"#,
    );
    assert!(matches!(model_err(&m), ThreeMfError::ComponentCycle { .. }));
}

#[test]
fn build_item_of_type_other() {
    let objects = tetra_object(1, r#"type="other""#)
        + r#"<object id="2"><components><component objectid="1"/></components></object>"#;
    let m = model("", &objects, r#"<item objectid="1"/>"#);
    assert!(matches!(
        model_err(&m),
        ThreeMfError::BuildItemOther { object: 1, .. }
    ));
}

#[test]
fn an_other_object_under_components_is_read_and_not_printed() {
    // As OrcaSlicer and Bambu Studio store a modifier: an `other` mesh object placed by the
    // components of the `model` object the build item refers to.
    let objects = tetra_object(1, "")
        + &tetra_object(3, r#"type="other""#)
        + r#"<object id="2"><components><component objectid="1"/><component objectid="3"/></components></object>"#;
    let m = model("", &objects, r#"<item objectid="2"/>"#);
    let package = threemf::read(&package(&m)).unwrap();
    let built = package.to_model();
    assert_eq!(
        built.objects[0].mesh.triangles.len(),
        4,
        "the tetrahedron alone"
    );
    assert_eq!(package.object_parts(2).unwrap().len(), 2);
}

#[test]
fn too_many_triangles_from_a_component_bomb() {
    // Each level doubles the one below: 2^30 copies of four triangles from a few kilobytes.
    let mut objects = tetra_object(1, "");
    for id in 2..32 {
        objects += &format!(
            r#"<object id="{id}"><components><component objectid="{0}"/><component objectid="{0}"/></components></object>"#,
            id - 1
        );
    }
    let m = model("", &objects, r#"<item objectid="31"/>"#);
    assert!(
        matches!(model_err(&m), ThreeMfError::TooManyTriangles { count, .. } if count == 4 << 30)
    );
}

#[test]
fn mirrored_items_keep_positive_volume_and_units_are_kept() {
    let objects = tetra_object(1, "")
        + r#"<object id="2" name="pair"><components><component objectid="1" transform="2 0 0 0 2 0 0 0 2 10 0 0"/></components></object>"#;
    let m = model(
        "",
        &objects,
        r#"<item objectid="2" transform="-1 0 0 0 1 0 0 0 1 0 0 0"/>"#,
    )
    .replace("millimeter", "inch");
    let p = threemf::read(&package(&m)).unwrap();
    let model = p.to_model();
    assert_eq!(model.unit, Unit::Inch);
    let mesh = &model.objects[0].mesh;
    assert_eq!(model.objects[0].name.as_deref(), Some("pair"));
    assert!(
        (mesh.signed_volume() - 8.0 / 6.0).abs() < 1e-12,
        "{}",
        mesh.signed_volume()
    );
    let b = mesh.bounds();
    assert_eq!((b.min.x, b.max.x), (-12.0, -10.0));
}

#[test]
fn production_extension_parts_are_followed() {
    let root = model(
        r#"xmlns:p="http://schemas.microsoft.com/3dmanufacturing/production/2015/06" requiredextensions="p""#,
        r#"<object id="2" p:UUID="x"><components><component p:path="/3D/Objects/object_1.model" objectid="1" transform="1 0 0 0 1 0 0 0 1 0 0 5"/></components></object>"#,
        r#"<item objectid="2" p:UUID="y" printable="1"/>"#,
    );
    let sub = model(
        r#"xmlns:p="http://schemas.microsoft.com/3dmanufacturing/production/2015/06""#,
        &tetra_object(1, ""),
        "",
    );
    let r = rels(&[("/3D/3dmodel.model", MODEL_REL)]);
    let mr = rels(&[("/3D/Objects/object_1.model", MODEL_REL)]);
    let bytes = zip(&[
        ("[Content_Types].xml", CT.as_bytes()),
        ("_rels/.rels", r.as_bytes()),
        ("3D/3dmodel.model", root.as_bytes()),
        ("3D/_rels/3dmodel.model.rels", mr.as_bytes()),
        ("3D/Objects/object_1.model", sub.as_bytes()),
    ]);
    let p = threemf::read(&bytes).unwrap();
    let m = p.to_model();
    assert_eq!(m.objects.len(), 1);
    assert_eq!(m.objects[0].mesh.bounds().min.z, 5.0);
    // A p:path to a part that is not there.
    let bytes = zip(&[
        ("[Content_Types].xml", CT.as_bytes()),
        ("_rels/.rels", r.as_bytes()),
        ("3D/3dmodel.model", root.as_bytes()),
    ]);
    assert!(
        matches!(err(&bytes), ThreeMfError::MissingPart { ref part, .. } if part == "/3D/Objects/object_1.model")
    );
}
