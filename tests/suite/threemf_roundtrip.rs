//! Project round-trip: a slicer project read, one object's mesh replaced, written back. Every
//! other zip entry must be byte-identical, inflated and inside the zip (the same compressed
//! bytes, CRC-32 and compression method), the model XML outside the replaced `<mesh>` too,
//! and the slicer's own per-volume triangle counts must follow the new mesh.

use crate::common;

use std::io::{Read, Write};
use std::path::Path;
use std::process::Command;
use tabby::io::Object;
use tabby::io::threemf::{self, PartKind, PartsLayout, PartsPlacement, ThreeMfError};
use tabby::mesh::{Mesh, primitives};

/// A binary STL of `mesh`.
fn binary_stl(mesh: &Mesh) -> Vec<u8> {
    let mut out = vec![0u8; 80];
    out.extend_from_slice(&(mesh.triangles.len() as u32).to_le_bytes());
    for t in 0..mesh.triangles.len() {
        let n = mesh.face_cross(t).normalize_or_zero();
        for v in std::iter::once(n).chain(mesh.corners(t)) {
            for c in v.to_array() {
                out.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0, 0]);
    }
    out
}

fn prusa_info(prusa: &Path, file: &Path) -> String {
    let out = Command::new(prusa)
        .arg("--info")
        .arg(file)
        .output()
        .unwrap();
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// One zip entry as stored: name, CRC-32, compression method, modification time and the
/// compressed bytes.
type RawEntry = (
    String,
    u32,
    zip::CompressionMethod,
    Option<zip::DateTime>,
    Vec<u8>,
);

/// Every entry of a zip archive as stored, in archive order.
fn raw_entries(bytes: &[u8]) -> Vec<RawEntry> {
    let mut a = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
    (0..a.len())
        .map(|i| {
            let mut f = a.by_index_raw(i).unwrap();
            let mut raw = Vec::new();
            f.read_to_end(&mut raw).unwrap();
            (
                String::from_utf8_lossy(f.name_raw()).into_owned(),
                f.crc32(),
                f.compression(),
                f.last_modified(),
                raw,
            )
        })
        .collect()
}

/// Checks that every entry of `written` other than `rewritten` is stored exactly as in
/// `original`, and that the rewritten ones did change.
fn untouched_entries_are_raw_identical(original: &[u8], written: &[u8], rewritten: &[&str]) {
    let (a, b) = (raw_entries(original), raw_entries(written));
    assert_eq!(
        a.iter().map(|e| &e.0).collect::<Vec<_>>(),
        b.iter().map(|e| &e.0).collect::<Vec<_>>()
    );
    for (x, y) in a.iter().zip(&b) {
        if rewritten.contains(&x.0.as_str()) {
            assert_ne!(x.1, y.1, "{}: rewritten but its CRC did not change", x.0);
            assert_eq!(x.2, y.2, "{}: compression method changed", x.0);
        } else {
            assert_eq!(x, y, "{}: not copied as stored", x.0);
        }
    }
}

/// The text of `entry` outside the first `<mesh>…</mesh>`.
fn outside_mesh(text: &str) -> (String, String) {
    let a = text.find("<mesh>").unwrap();
    let b = text.find("</mesh>").unwrap() + "</mesh>".len();
    (text[..a].to_owned(), text[b..].to_owned())
}

#[test]
fn prusa_project_with_a_replaced_mesh() {
    let Some(prusa) = common::program("prusa-slicer") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let stl = dir.path().join("cube.stl");
    std::fs::write(&stl, binary_stl(&primitives::cube(20.0))).unwrap();
    let project = dir.path().join("proj.3mf");
    common::prusa_export_3mf(&prusa, &stl, &project);
    let bytes = std::fs::read(&project).unwrap();
    let mut package = threemf::read(&bytes).unwrap();
    let (id, _, _) = package.objects()[0];
    let before = package.object_mesh(id).unwrap();
    assert_eq!(before.triangles.len(), 12);

    let sphere = primitives::uv_sphere(9.0, 20, 40);
    package.replace_mesh(id, &sphere).unwrap();
    let out_path = dir.path().join("out.3mf");
    let written = package.write().unwrap();
    std::fs::write(&out_path, &written).unwrap();

    let info = prusa_info(&prusa, &out_path);
    assert!(info.contains("manifold = yes"), "{info}");
    assert!(
        info.contains(&format!("number_of_facets = {}", sphere.triangles.len())),
        "{info}"
    );

    let original = threemf::read(&bytes).unwrap();
    let back = threemf::read(&written).unwrap();
    assert_eq!(
        back.entries().collect::<Vec<_>>(),
        original.entries().collect::<Vec<_>>()
    );
    for entry in original.entries() {
        let (a, b) = (original.entry(entry).unwrap(), back.entry(entry).unwrap());
        match entry {
            "3D/3dmodel.model" => {
                let (a, b) = (
                    std::str::from_utf8(a).unwrap(),
                    std::str::from_utf8(b).unwrap(),
                );
                assert_eq!(
                    outside_mesh(a),
                    outside_mesh(b),
                    "model XML outside the mesh changed"
                );
            }
            "Metadata/Slic3r_PE_model.config" => {
                let b = std::str::from_utf8(b).unwrap();
                let lastid = format!("lastid=\"{}\"", sphere.triangles.len() - 1);
                assert!(b.contains(&lastid), "{b}");
                let a = std::str::from_utf8(a)
                    .unwrap()
                    .replace("lastid=\"11\"", &lastid);
                assert_eq!(a, b, "only lastid changes");
            }
            _ => assert_eq!(a, b, "{entry} changed"),
        }
    }
    assert_eq!(back.object_mesh(id).unwrap(), sphere);
    assert_eq!(back.unit(), original.unit());
    untouched_entries_are_raw_identical(
        &bytes,
        &written,
        &["3D/3dmodel.model", "Metadata/Slic3r_PE_model.config"],
    );
}

#[test]
fn prusa_object_with_several_volumes_replaces_one_volume_and_moves_the_others_ranges() {
    let Some(prusa) = common::program("prusa-slicer") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let stl = dir.path().join("cube.stl");
    std::fs::write(&stl, binary_stl(&primitives::cube(20.0))).unwrap();
    let project = dir.path().join("proj.3mf");
    common::prusa_export_3mf(&prusa, &stl, &project);
    let original = threemf::read(&std::fs::read(&project).unwrap()).unwrap();
    // Split the one volume in two, as PrusaSlicer writes a part added to an object.
    let config = std::str::from_utf8(original.entry("Metadata/Slic3r_PE_model.config").unwrap())
        .unwrap()
        .replace("lastid=\"11\"", "lastid=\"5\"")
        .replace(
            "</object>",
            "<volume firstid=\"6\" lastid=\"11\"><metadata type=\"volume\" key=\"volume_type\" \
             value=\"ParameterModifier\"/></volume></object>",
        );
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for entry in original.entries() {
        w.start_file(entry, zip::write::SimpleFileOptions::default())
            .unwrap();
        let data = if entry == "Metadata/Slic3r_PE_model.config" {
            config.as_bytes()
        } else {
            original.entry(entry).unwrap()
        };
        w.write_all(data).unwrap();
    }
    let mut package = threemf::read(&w.finish().unwrap().into_inner()).unwrap();
    let (id, _, _) = package.objects()[0];
    // Its parts as PrusaSlicer sees them: the volumes, of their volume types.
    let parts = package.slicer_parts(id).unwrap();
    let kinds: Vec<PartKind> = parts.iter().map(|p| p.kind).collect();
    assert_eq!(kinds, vec![PartKind::Model, PartKind::Modifier]);
    assert!(parts.iter().all(|p| p.mesh.triangles.len() == 6));
    let e = package
        .replace_mesh(id, &primitives::cube(5.0))
        .unwrap_err();
    assert!(matches!(e, ThreeMfError::CannotReplace { .. }), "{e}");
    assert!(e.to_string().contains("say which one"), "{e}");
    assert_eq!(package.parts_layout(id).unwrap(), PartsLayout::PrusaVolumes);
    // One volume replaced: the modifier's six triangles follow the new part's twelve.
    let modifier = package.slicer_parts(id).unwrap()[1].mesh.clone();
    let small = primitives::cube(5.0);
    package.replace_part_mesh(id, 0, &small).unwrap();
    let back = threemf::read(&package.write().unwrap()).unwrap();
    let parts = back.slicer_parts(id).unwrap();
    // A volume's vertices are numbered as its triangles first use them.
    let corners = |m: &Mesh| {
        (0..m.triangles.len())
            .map(|t| m.corners(t))
            .collect::<Vec<_>>()
    };
    assert_eq!(corners(&parts[0].mesh), corners(&small));
    assert_eq!(parts[1].kind, PartKind::Modifier);
    assert_eq!(parts[1].mesh, modifier);
    assert_eq!(
        package.slicer_parts(id).unwrap()[1].mesh,
        modifier,
        "before writing too"
    );
    let config =
        std::str::from_utf8(back.entry("Metadata/Slic3r_PE_model.config").unwrap()).unwrap();
    assert!(
        config.contains("<volume firstid=\"0\" lastid=\"11\">")
            && config.contains("<volume firstid=\"12\" lastid=\"17\">"),
        "{config}"
    );
}

const CT: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">
 <Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>
 <Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>
 <Default Extension="png" ContentType="image/png"/>
 <Default Extension="config" ContentType="text/xml"/>
</Types>"#;

/// A package laid out as Bambu Studio and OrcaSlicer write it: the root object 2 holds a
/// component pointing at object 1 of `/3D/Objects/object_1.model`.
fn bambu_like() -> Vec<u8> {
    let root = r#"<?xml version="1.0" encoding="UTF-8"?>
<model unit="millimeter" xml:lang="en-US" xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02" xmlns:BambuStudio="http://schemas.bambulab.com/package/2021" xmlns:p="http://schemas.microsoft.com/3dmanufacturing/production/2015/06" requiredextensions="p">
 <metadata name="Application">BambuStudio-01.09.00.70</metadata>
 <metadata name="BambuStudio:3mfVersion">1</metadata>
 <resources>
  <object id="2" p:UUID="00000001-61cb-4c03-9d28-80fed5dfa1dc" type="model">
   <components>
    <component p:path="/3D/Objects/object_1.model" objectid="1" p:UUID="00010000-b206-40ff-9872-83e8017abed1" transform="1 0 0 0 1 0 0 0 1 0 0 10"/>
   </components>
  </object>
 </resources>
 <build p:UUID="2c7c17d8-22b5-4d84-8835-1976022ea369">
  <item objectid="2" p:UUID="00000002-b1ec-4553-aec9-835e5b724bb4" transform="1 0 0 0 1 0 0 0 1 128 128 0" printable="1"/>
 </build>
</model>
"#;
    let mut sub = String::from(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<model unit="millimeter" xml:lang="en-US" xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02" xmlns:BambuStudio="http://schemas.bambulab.com/package/2021" xmlns:p="http://schemas.microsoft.com/3dmanufacturing/production/2015/06" requiredextensions="p">
 <metadata name="BambuStudio:3mfVersion">1</metadata>
 <resources>
  <object id="1" p:UUID="00010000-81cb-4c03-9d28-80fed5dfa1dc" type="model">
   <mesh>
    <vertices>
"#,
    );
    let cube = primitives::cube(20.0);
    for p in &cube.positions {
        sub += &format!(
            "     <vertex x=\"{}\" y=\"{}\" z=\"{}\"/>\n",
            p.x - 10.0,
            p.y - 10.0,
            p.z - 10.0
        );
    }
    sub += "    </vertices>\n    <triangles>\n";
    for [a, b, c] in &cube.triangles {
        sub += &format!("     <triangle v1=\"{a}\" v2=\"{b}\" v3=\"{c}\" paint_color=\"4\"/>\n");
    }
    sub += "    </triangles>\n   </mesh>\n  </object>\n </resources>\n <build/>\n</model>\n";
    let config = r#"<?xml version="1.0" encoding="UTF-8"?>
<config>
  <object id="2">
    <metadata key="name" value="cube.stl"/>
    <metadata key="extruder" value="1"/>
    <metadata face_count="12"/>
    <part id="1" subtype="normal_part">
      <metadata key="name" value="cube.stl"/>
      <metadata key="matrix" value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
      <mesh_stat face_count="12" edges_fixed="0" degenerate_facets="0" facets_removed="0" facets_reversed="0" backwards_edges="0"/>
    </part>
  </object>
  <plate>
    <metadata key="plater_id" value="1"/>
    <model_instance>
      <metadata key="object_id" value="2"/>
    </model_instance>
  </plate>
</config>
"#;
    let rels = r#"<?xml version="1.0" encoding="UTF-8"?>
<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">
 <Relationship Target="/3D/3dmodel.model" Id="rel-1" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>
 <Relationship Target="/Metadata/plate_1.png" Id="rel-2" Type="http://schemas.openxmlformats.org/package/2006/relationships/metadata/thumbnail"/>
</Relationships>"#;
    let model_rels = r#"<?xml version="1.0" encoding="UTF-8"?>
<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">
 <Relationship Target="/3D/Objects/object_1.model" Id="rel-1" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>
</Relationships>"#;
    let png: &[u8] = b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR (not decoded)";
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for (name, data) in [
        ("[Content_Types].xml", CT.as_bytes()),
        ("_rels/.rels", rels.as_bytes()),
        ("3D/3dmodel.model", root.as_bytes()),
        ("3D/_rels/3dmodel.model.rels", model_rels.as_bytes()),
        ("3D/Objects/object_1.model", sub.as_bytes()),
        ("Metadata/model_settings.config", config.as_bytes()),
        ("Metadata/plate_1.png", png),
    ] {
        w.start_file(name, zip::write::SimpleFileOptions::default())
            .unwrap();
        w.write_all(data).unwrap();
    }
    w.finish().unwrap().into_inner()
}

#[test]
fn bambu_layout_project_with_a_replaced_mesh() {
    let bytes = bambu_like();
    let mut package = threemf::read(&bytes).unwrap();
    assert!(package.warnings().is_empty(), "{:?}", package.warnings());
    let before = package.to_model();
    assert_eq!(before.objects.len(), 1);
    assert_eq!(before.objects[0].mesh.bounds().min.z, 0.0);

    // The object's own frame includes the component's 10 mm lift.
    let sphere = primitives::uv_sphere(10.0, 8, 16)
        .transformed(|p| p + tabby::mesh::Vec3::new(0.0, 0.0, 10.0), false);
    package.replace_mesh(2, &sphere).unwrap();
    let written = package.write().unwrap();
    let back = threemf::read(&written).unwrap();
    let original = threemf::read(&bytes).unwrap();
    for entry in original.entries() {
        let (a, b) = (original.entry(entry).unwrap(), back.entry(entry).unwrap());
        match entry {
            "3D/Objects/object_1.model" => {
                let (a, b) = (
                    std::str::from_utf8(a).unwrap(),
                    std::str::from_utf8(b).unwrap(),
                );
                assert_eq!(outside_mesh(a), outside_mesh(b));
            }
            "Metadata/model_settings.config" => {
                let n = sphere.triangles.len();
                let a = std::str::from_utf8(a)
                    .unwrap()
                    .replace("face_count=\"12\"", &format!("face_count=\"{n}\""));
                assert_eq!(a, std::str::from_utf8(b).unwrap());
            }
            _ => assert_eq!(a, b, "{entry} changed"),
        }
    }
    let m = back.to_model();
    assert_eq!(m.objects[0].mesh.triangles.len(), sphere.triangles.len());
    let b = m.objects[0].mesh.bounds();
    assert!(
        (b.min.z - 0.0).abs() < 1e-9 && (b.max.z - 20.0).abs() < 1e-9,
        "{b:?}"
    );
    assert!((b.min.x - 118.0).abs() < 1e-9, "{b:?}");
    let object_mesh = back.object_mesh(2).unwrap();
    for (p, q) in object_mesh.positions.iter().zip(&sphere.positions) {
        assert!((*p - *q).length() < 1e-12);
    }
    untouched_entries_are_raw_identical(
        &bytes,
        &written,
        &[
            "3D/Objects/object_1.model",
            "Metadata/model_settings.config",
        ],
    );
}

#[test]
fn writing_back_without_changes_copies_every_entry_as_stored() {
    let bytes = bambu_like();
    let written = threemf::read(&bytes).unwrap().write().unwrap();
    untouched_entries_are_raw_identical(&bytes, &written, &[]);
}

#[test]
fn replacing_a_missing_object_is_refused() {
    let mut package = threemf::read(&bambu_like()).unwrap();
    let e = package.replace_mesh(9, &primitives::cube(1.0)).unwrap_err();
    assert!(
        matches!(e, ThreeMfError::CannotReplace { object: 9, .. }),
        "{e}"
    );
}

/// A core package: base materials, a cube (id 1) and a tube (id 5) coloured by the materials.
fn plain_with_materials() -> Vec<u8> {
    let mesh = |m: &Mesh| {
        let mut s = String::from("<mesh>\n    <vertices>\n");
        for p in &m.positions {
            s += &format!("     <vertex x=\"{}\" y=\"{}\" z=\"{}\"/>\n", p.x, p.y, p.z);
        }
        s += "    </vertices>\n    <triangles>\n";
        for [a, b, c] in &m.triangles {
            s += &format!("     <triangle v1=\"{a}\" v2=\"{b}\" v3=\"{c}\"/>\n");
        }
        s + "    </triangles>\n   </mesh>"
    };
    let model = format!(
        r##"<?xml version="1.0" encoding="UTF-8"?>
<model unit="millimeter" xml:lang="en-US" xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02">
 <!-- made by hand -->
 <resources>
  <basematerials id="2">
   <base name="red" displaycolor="#FF0000"/>
  </basematerials>
  <object id="1" type="model" name="keep">
   {}
  </object>
  <object id="5" name="tube" pid="2" pindex="0" type="model">
   {}
  </object>
 </resources>
 <build>
  <item objectid="1"/>
  <item objectid="5" transform="1 0 0 0 1 0 0 0 1 40 0 0"/>
 </build>
</model>
"##,
        mesh(&primitives::cube(10.0)),
        mesh(&primitives::cylinder(5.0, 10.0, 24, 2))
    );
    let rels = r#"<?xml version="1.0" encoding="UTF-8"?>
<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">
 <Relationship Target="/3D/3dmodel.model" Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>
</Relationships>"#;
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for (name, data) in [
        ("[Content_Types].xml", CT),
        ("_rels/.rels", rels),
        ("3D/3dmodel.model", model.as_str()),
    ] {
        w.start_file(name, zip::write::SimpleFileOptions::default())
            .unwrap();
        w.write_all(data.as_bytes()).unwrap();
    }
    w.finish().unwrap().into_inner()
}

#[test]
fn a_mesh_object_written_as_parts_becomes_components_of_new_objects() {
    let bytes = plain_with_materials();
    let mut package = threemf::read(&bytes).unwrap();
    let tube = package.object_mesh(5).unwrap();
    let bump =
        primitives::cube(2.0).transformed(|p| p + tabby::mesh::Vec3::new(4.5, 0.0, 4.0), false);
    assert_eq!(package.parts_layout(5).unwrap(), PartsLayout::Components);
    let parts = [
        Object {
            name: Some("tube base".into()),
            id: None,
            mesh: tube.clone(),
        },
        Object {
            name: Some("tube texture".into()),
            id: None,
            mesh: bump.clone(),
        },
    ];
    let placed = package.replace_with_parts(5, &parts, &[]).unwrap();
    assert_eq!(placed, PartsPlacement::Components { ids: vec![6, 7] });
    let e = package.replace_mesh(5, &tube).unwrap_err();
    assert!(
        matches!(e, ThreeMfError::CannotReplace { object: 5, .. }),
        "{e}"
    );
    let written = package.write().unwrap();
    untouched_entries_are_raw_identical(&bytes, &written, &["3D/3dmodel.model"]);

    let back = threemf::read(&written).unwrap();
    assert!(back.warnings().is_empty(), "{:?}", back.warnings());
    let ids: Vec<u32> = back.objects().iter().map(|o| o.0).collect();
    assert_eq!(ids, vec![1, 6, 7, 5], "the parts just before their object");
    let got = back.object_parts(5).unwrap();
    assert_eq!(got.len(), 2);
    assert_eq!((got[0].id, &got[0].mesh), (Some(6), &tube));
    assert_eq!((got[1].id, &got[1].mesh), (Some(7), &bump));
    assert_eq!(back.object_parts(1).unwrap().len(), 1);
    // The build still places the object (now the two parts) where it was.
    let built = back.to_model();
    assert_eq!(built.objects.len(), 2);
    let b = built.objects[1].mesh.bounds();
    assert!((b.min.x - 35.0).abs() < 1e-12, "{b:?}");

    // The XML around the object is as it was; the materials moved to the mesh objects.
    let text = std::str::from_utf8(back.entry("3D/3dmodel.model").unwrap()).unwrap();
    let old = std::str::from_utf8(&raw_model(&bytes)).unwrap().to_owned();
    let head = &old[..old.find("<object id=\"5\"").unwrap()];
    assert!(text.starts_with(head));
    assert!(text.ends_with(&old[old.find("  </object>\n </resources>").unwrap()..]));
    assert!(
        text.contains("<object id=\"6\" type=\"model\" name=\"tube base\" pid=\"2\" pindex=\"0\">"),
        "{text}"
    );
    assert!(text.contains("<object id=\"5\" name=\"tube\" type=\"model\">\n   <components>\n    <component objectid=\"6\"/>\n    <component objectid=\"7\"/>\n   </components>"), "{text}");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("parts.3mf");
    std::fs::write(&path, &written).unwrap();
    if let Some(v) = common::lib3mf_strict(std::slice::from_ref(&path)) {
        assert_eq!(v[0].error, None);
        assert_eq!(v[0].meshes, 3);
        assert!(v[0].manifold_and_oriented);
    }
}

/// The start part's text of a package.
fn raw_model(bytes: &[u8]) -> Vec<u8> {
    let mut a = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
    let mut out = Vec::new();
    a.by_name("3D/3dmodel.model")
        .unwrap()
        .read_to_end(&mut out)
        .unwrap();
    out
}

/// `bytes` (a zip) without its entry `name`.
fn without_entry(bytes: &[u8], name: &str) -> Vec<u8> {
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for i in 0..zip.len() {
        let file = zip.by_index_raw(i).unwrap();
        if file.name().ok().as_deref() != Some(name) {
            w.raw_copy_file(file).unwrap();
        }
    }
    w.finish().unwrap().into_inner()
}

#[test]
fn an_object_made_of_components_is_written_as_parts_only_where_model_settings_list_them() {
    let bytes = bambu_like();
    let package = threemf::read(&bytes).unwrap();
    assert_eq!(package.parts_layout(2).unwrap(), PartsLayout::BambuParts);
    let mut package =
        threemf::read(&without_entry(&bytes, "Metadata/model_settings.config")).unwrap();
    let e = package.parts_layout(2).unwrap_err();
    assert!(
        matches!(&e, ThreeMfError::CannotReplace { object: 2, reason } if reason.contains("components")),
        "{e}"
    );
    let part = Object {
        name: None,
        id: None,
        mesh: primitives::cube(1.0),
    };
    assert!(package.replace_with_parts(2, &[part], &[]).is_err());
    assert!(package.parts_layout(9).is_err());
}

#[test]
fn a_prusa_object_written_as_parts_becomes_two_volumes() {
    let Some(prusa) = common::program("prusa-slicer") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let stl = dir.path().join("cube.stl");
    std::fs::write(&stl, binary_stl(&primitives::cube(20.0))).unwrap();
    let project = dir.path().join("proj.3mf");
    common::prusa_export_3mf(&prusa, &stl, &project);
    let bytes = std::fs::read(&project).unwrap();
    let mut package = threemf::read(&bytes).unwrap();
    let (id, _, _) = package.objects()[0];
    assert_eq!(package.parts_layout(id).unwrap(), PartsLayout::PrusaVolumes);
    let base = package.object_mesh(id).unwrap();
    let top = base.bounds().max;
    let bump =
        primitives::cube(4.0).transformed(|p| p + tabby::mesh::Vec3::new(-2.0, -2.0, top.z), false);
    let parts = [
        Object {
            name: Some("cube base".into()),
            id: None,
            mesh: base.clone(),
        },
        Object {
            name: Some("cube texture".into()),
            id: None,
            mesh: bump.clone(),
        },
    ];
    let placed = package.replace_with_parts(id, &parts, &[]).unwrap();
    assert_eq!(
        placed,
        PartsPlacement::PrusaVolumes {
            first_volume: 0,
            triangles: vec![[0, 11], [12, 23]]
        }
    );
    let written = package.write().unwrap();
    untouched_entries_are_raw_identical(
        &bytes,
        &written,
        &["3D/3dmodel.model", "Metadata/Slic3r_PE_model.config"],
    );
    let back = threemf::read(&written).unwrap();
    let got = back.object_parts(id).unwrap();
    assert_eq!(got.len(), 2, "split by the config's volumes");
    // The same triangles, their vertices numbered in the order they are first used.
    let corners = |m: &Mesh| -> Vec<[[f64; 3]; 3]> {
        (0..m.triangles.len())
            .map(|t| m.corners(t).map(|p| p.to_array()))
            .collect()
    };
    assert_eq!(corners(&got[0].mesh), corners(&base));
    assert_eq!(corners(&got[1].mesh), corners(&bump));
    assert_eq!(got[1].name.as_deref(), Some("cube texture"));

    // PrusaSlicer reads one object of two volumes: its own export says so.
    let out = dir.path().join("out.3mf");
    std::fs::write(&out, &written).unwrap();
    let again = dir.path().join("again.3mf");
    common::prusa_export_3mf(&prusa, &out, &again);
    let reread = threemf::read(&std::fs::read(&again).unwrap()).unwrap();
    let config =
        std::str::from_utf8(reread.entry("Metadata/Slic3r_PE_model.config").unwrap()).unwrap();
    assert_eq!(config.matches("<object ").count(), 1, "{config}");
    assert_eq!(config.matches("<volume ").count(), 2, "{config}");
    assert!(config.contains("value=\"cube texture\""), "{config}");
    assert!(prusa_info(&prusa, &out).contains("manifold = yes"));
}
