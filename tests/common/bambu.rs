//! OrcaSlicer / Bambu Studio projects made in the test, laid out as their exporter writes them
//! (`_BBS_3MF_Exporter` in `src/libslic3r/Format/bbs_3mf.cpp`): the start part holds one
//! components object whose components place the parts' mesh objects, which live in
//! `3D/Objects/object_1.model` (`_add_object_components_to_stream`,
//! `_add_mesh_to_object_stream`), each mesh in its part's own frame and each component's
//! transform that part's matrix; `Metadata/model_settings.config` lists the object and a
//! `<part id subtype>` per mesh object with its name, matrix, extruder and mesh statistics
//! (`_add_model_config_file_to_archive`); `3D/_rels/3dmodel.model.rels` points at the object
//! file. Ids follow the exporter: the parts 1…n, the object n + 1. The one thing left out is
//! the `printable` attribute the exporter puts on build items, which lib3mf's strict reader
//! refuses (it is no core attribute), so that lib3mf can check the input and the output.

use glam::DVec3;
use std::io::Write;
use tabby::mesh::Mesh;

/// One part of the object.
#[derive(Clone, Copy)]
pub struct Part<'a> {
    /// Its name.
    pub name: &'a str,
    /// `normal_part`, `modifier_part`, `negative_part`, `support_blocker` or
    /// `support_enforcer`.
    pub subtype: &'a str,
    /// Its mesh in its own frame.
    pub mesh: &'a Mesh,
    /// Where the object's frame holds it: its component's translation.
    pub offset: DVec3,
    /// Its extruder, when set.
    pub extruder: Option<u32>,
}

/// The id of the object in a [`project`] of `parts` parts.
pub fn object_id(parts: usize) -> u32 {
    parts as u32 + 1
}

const NS: &str = r#"xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02" xmlns:BambuStudio="http://schemas.bambulab.com/package/2021" xmlns:p="http://schemas.microsoft.com/3dmanufacturing/production/2015/06" requiredextensions="p""#;

fn uuid(kind: u32, id: u32) -> String {
    format!("{id:08x}-{kind:04x}-4c03-9d28-80fed5dfa1dc")
}

/// The project's bytes: one object named `name` of `parts`, on the plate at `at`.
pub fn project(name: &str, parts: &[Part], at: DVec3) -> Vec<u8> {
    let object = object_id(parts.len());
    let mut sub = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<model unit=\"millimeter\" xml:lang=\"en-US\" {NS}>\n \
         <metadata name=\"BambuStudio:3mfVersion\">1</metadata>\n <resources>\n"
    );
    let mut components = String::new();
    for (k, p) in parts.iter().enumerate() {
        let id = k as u32 + 1;
        let kind = if p.subtype == "normal_part" {
            "model"
        } else {
            "other"
        };
        sub += &format!(
            "  <object id=\"{id}\" p:UUID=\"{}\" type=\"{kind}\">\n   <mesh>\n    <vertices>\n",
            uuid(1, id)
        );
        for v in &p.mesh.positions {
            sub += &format!(
                "     <vertex x=\"{}\" y=\"{}\" z=\"{}\"/>\n",
                v.x as f32, v.y as f32, v.z as f32
            );
        }
        sub += "    </vertices>\n    <triangles>\n";
        for [a, b, c] in &p.mesh.triangles {
            sub += &format!("     <triangle v1=\"{a}\" v2=\"{b}\" v3=\"{c}\"/>\n");
        }
        sub += "    </triangles>\n   </mesh>\n  </object>\n";
        components += &format!(
            "    <component p:path=\"/3D/Objects/object_1.model\" objectid=\"{id}\" p:UUID=\"{}\" \
             transform=\"1 0 0 0 1 0 0 0 1 {} {} {}\"/>\n",
            uuid(2, id),
            p.offset.x,
            p.offset.y,
            p.offset.z
        );
    }
    sub += " </resources>\n <build/>\n</model>\n";
    let root = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<model unit=\"millimeter\" xml:lang=\"en-US\" {NS}>\n \
         <metadata name=\"Application\">BambuStudio-01.10.00.00</metadata>\n \
         <metadata name=\"BambuStudio:3mfVersion\">1</metadata>\n <resources>\n  \
         <object id=\"{object}\" p:UUID=\"{}\" type=\"model\">\n   <components>\n{components}   \
         </components>\n  </object>\n </resources>\n <build p:UUID=\"2c7c17d8-22b5-4d84-8835-1976022ea369\">\n  \
         <item objectid=\"{object}\" p:UUID=\"{}\" transform=\"1 0 0 0 1 0 0 0 1 {} {} {}\"/>\n \
         </build>\n</model>\n",
        uuid(3, object),
        uuid(4, object),
        at.x,
        at.y,
        at.z
    );
    let faces: usize = parts.iter().map(|p| p.mesh.triangles.len()).sum();
    let mut config = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<config>\n  <object id=\"{object}\">\n    \
         <metadata key=\"name\" value=\"{name}\"/>\n    <metadata key=\"extruder\" value=\"1\"/>\n    \
         <metadata face_count=\"{faces}\"/>\n"
    );
    for (k, p) in parts.iter().enumerate() {
        let o = p.offset;
        config += &format!(
            "    <part id=\"{}\" subtype=\"{}\">\n      <metadata key=\"name\" value=\"{}\"/>\n      \
             <metadata key=\"matrix\" value=\"1 0 0 {} 0 1 0 {} 0 0 1 {} 0 0 0 1\"/>\n      \
             <metadata key=\"source_file\" value=\"{}.stl\"/>\n",
            k + 1,
            p.subtype,
            p.name,
            o.x,
            o.y,
            o.z,
            p.name
        );
        if let Some(e) = p.extruder {
            config += &format!("      <metadata key=\"extruder\" value=\"{e}\"/>\n");
        }
        config += &format!(
            "      <mesh_stat face_count=\"{}\" edges_fixed=\"0\" degenerate_facets=\"0\" \
             facets_removed=\"0\" facets_reversed=\"0\" backwards_edges=\"0\"/>\n    </part>\n",
            p.mesh.triangles.len()
        );
    }
    config += &format!(
        "  </object>\n  <plate>\n    <metadata key=\"plater_id\" value=\"1\"/>\n    \
         <metadata key=\"locked\" value=\"false\"/>\n    <model_instance>\n      \
         <metadata key=\"object_id\" value=\"{object}\"/>\n      \
         <metadata key=\"instance_id\" value=\"0\"/>\n    </model_instance>\n  </plate>\n  \
         <assemble>\n  </assemble>\n</config>\n"
    );
    let content_types = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<Types xmlns=\"http://schemas.openxmlformats.org/package/2006/content-types\">\n \
         <Default Extension=\"rels\" ContentType=\"application/vnd.openxmlformats-package.relationships+xml\"/>\n \
         <Default Extension=\"model\" ContentType=\"application/vnd.ms-package.3dmanufacturing-3dmodel+xml\"/>\n \
         <Default Extension=\"config\" ContentType=\"text/xml\"/>\n</Types>";
    let rels = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">\n \
         <Relationship Target=\"/3D/3dmodel.model\" Id=\"rel-1\" Type=\"http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel\"/>\n</Relationships>";
    let model_rels = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">\n \
         <Relationship Target=\"/3D/Objects/object_1.model\" Id=\"rel-1\" Type=\"http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel\"/>\n</Relationships>";
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for (entry, data) in [
        ("[Content_Types].xml", content_types.as_bytes()),
        ("_rels/.rels", rels.as_bytes()),
        ("3D/3dmodel.model", root.as_bytes()),
        ("3D/_rels/3dmodel.model.rels", model_rels.as_bytes()),
        ("3D/Objects/object_1.model", sub.as_bytes()),
        ("Metadata/model_settings.config", config.as_bytes()),
    ] {
        w.start_file(entry, zip::write::SimpleFileOptions::default())
            .expect("a zip entry");
        w.write_all(data).expect("write a zip entry");
    }
    w.finish().expect("finish the zip").into_inner()
}
