//! OrcaSlicer / Bambu Studio projects made in the test, laid out as their exporter writes them
//! (`_BBS_3MF_Exporter` in `src/libslic3r/Format/bbs_3mf.cpp`, `_add_model_file_to_archive`
//! with the split model of the production extension): the start part holds only components
//! objects, one per object, whose components place the parts' mesh objects
//! (`_add_object_components_to_stream`), and the mesh objects live only in one model file per
//! object under `3D/Objects/` (`_add_mesh_to_object_stream`, written as a sub-model with an
//! empty `<build/>`), each mesh in its part's own frame and each component's transform that
//! part's matrix; `Metadata/model_settings.config` lists each object and a `<part id
//! subtype>` per mesh object with its name, matrix, extruder and mesh statistics
//! (`_add_model_config_file_to_archive`); `3D/_rels/3dmodel.model.rels` points at the object
//! files. Ids and UUIDs follow the exporter: object k's parts take the ids after the previous
//! object's, the object the id after its parts; UUIDs are the exporter's counters with its
//! suffixes. Two writers are told apart ([`Writer`]): Bambu Studio's files `object_K.model`
//! with modifiers and negative volumes as `type="other"` mesh objects, and OrcaSlicer's newest,
//! `NAME_K.model` with every mesh object `type="model"` (its change for 3MF core §3.4.3.1:
//! "items MUST NOT reference objects of type other"), where only the config says what a part
//! is. The one thing left out is the `printable` and `auto_drop` attributes the exporter puts
//! on build items, which lib3mf's strict reader refuses (they are no core attributes), so
//! that lib3mf can check the input and the output.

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
    /// Paint on every one of its triangles (`paint_color="4"`), when set.
    pub paint: Option<&'a str>,
}

/// Which exporter's layout a package follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Writer {
    /// Bambu Studio: object files `3D/Objects/object_K.model`, parts that are not model parts
    /// as `type="other"` mesh objects.
    Bambu,
    /// OrcaSlicer's newest: object files `3D/Objects/NAME_K.model`, every mesh object
    /// `type="model"`.
    Orca,
    /// As [`Writer::Orca`], with the `printable="1" auto_drop="0"` attributes on build items
    /// that the exporter writes and lib3mf's strict reader refuses.
    OrcaExact,
}

/// One object of a package: its parts, on the plate at `at`.
#[derive(Clone, Copy)]
pub struct Object<'a> {
    /// Its name.
    pub name: &'a str,
    /// Its parts.
    pub parts: &'a [Part<'a>],
    /// Its build item's translation.
    pub at: DVec3,
}

/// The id of the object in a [`project`] of `parts` parts.
pub fn object_id(parts: usize) -> u32 {
    parts as u32 + 1
}

/// The ids of each object's parts and of the object itself, as the exporter numbers them.
pub fn ids(objects: &[Object]) -> Vec<(Vec<u32>, u32)> {
    let mut next = 1;
    objects
        .iter()
        .map(|o| {
            let parts: Vec<u32> = (next..next + o.parts.len() as u32).collect();
            let object = next + o.parts.len() as u32;
            next = object + 1;
            (parts, object)
        })
        .collect()
}

/// The object file of object `k` (from 1) named `name`.
pub fn object_file(writer: Writer, name: &str, k: usize) -> String {
    match writer {
        Writer::Bambu => format!("3D/Objects/object_{k}.model"),
        Writer::Orca | Writer::OrcaExact => format!("3D/Objects/{name}_{k}.model"),
    }
}

const NS: &str = r#"xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02" xmlns:BambuStudio="http://schemas.bambulab.com/package/2021" xmlns:p="http://schemas.microsoft.com/3dmanufacturing/production/2015/06" requiredextensions="p""#;

/// The exporter's UUIDs: a counter in 8 hex digits and a fixed suffix per kind.
fn uuid(counter: u32, suffix: &str) -> String {
    format!("{counter:08x}{suffix}")
}

const OBJECT_UUID: &str = "-61cb-4c03-9d28-80fed5dfa1dc";
const SUB_OBJECT_UUID: &str = "-81cb-4c03-9d28-80fed5dfa1dc";
const COMPONENT_UUID: &str = "-b206-40ff-9872-83e8017abed1";
const ITEM_UUID: &str = "-b1ec-4553-aec9-835e5b724bb4";

/// The project's bytes: one object named `name` of `parts`, on the plate at `at`, as Bambu
/// Studio writes it.
pub fn project(name: &str, parts: &[Part], at: DVec3) -> Vec<u8> {
    package(&[Object { name, parts, at }], Writer::Bambu)
}

/// The sub-model of object `k` (from 1): its parts' mesh objects.
fn object_model(writer: Writer, k: u32, parts: &[Part], ids: &[u32]) -> String {
    let mut sub = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<model unit=\"millimeter\" xml:lang=\"en-US\" {NS}>\n \
         <metadata name=\"BambuStudio:3mfVersion\">1</metadata>\n <resources>\n"
    );
    for (index, (p, id)) in parts.iter().zip(ids).enumerate() {
        let kind = match (writer, p.subtype) {
            (Writer::Bambu, s) if s != "normal_part" => "other",
            _ => "model",
        };
        sub += &format!(
            "  <object id=\"{id}\" p:UUID=\"{}\" type=\"{kind}\">\n   <mesh>\n    <vertices>\n",
            uuid(index as u32 + (k << 16), SUB_OBJECT_UUID)
        );
        for v in &p.mesh.positions {
            sub += &format!(
                "     <vertex x=\"{}\" y=\"{}\" z=\"{}\"/>\n",
                v.x as f32, v.y as f32, v.z as f32
            );
        }
        sub += "    </vertices>\n    <triangles>\n";
        let paint = p.paint.map_or(String::new(), |a| format!(" {a}"));
        for [a, b, c] in &p.mesh.triangles {
            sub += &format!("     <triangle v1=\"{a}\" v2=\"{b}\" v3=\"{c}\"{paint}/>\n");
        }
        sub += "    </triangles>\n   </mesh>\n  </object>\n";
    }
    sub + " </resources>\n <build/>\n</model>\n"
}

/// The `<object>` of `model_settings.config` for an object of id `object` and its parts.
fn object_config(name: &str, object: u32, parts: &[Part], ids: &[u32]) -> String {
    let faces: usize = parts.iter().map(|p| p.mesh.triangles.len()).sum();
    let mut config = format!(
        "  <object id=\"{object}\">\n    <metadata key=\"name\" value=\"{name}\"/>\n    \
         <metadata key=\"extruder\" value=\"1\"/>\n    <metadata face_count=\"{faces}\"/>\n"
    );
    for (p, id) in parts.iter().zip(ids) {
        let o = p.offset;
        config += &format!(
            "    <part id=\"{id}\" subtype=\"{}\">\n      <metadata key=\"name\" value=\"{}\"/>\n      \
             <metadata key=\"matrix\" value=\"1 0 0 {} 0 1 0 {} 0 0 1 {} 0 0 0 1\"/>\n      \
             <metadata key=\"source_file\" value=\"{}.stl\"/>\n",
            p.subtype, p.name, o.x, o.y, o.z, p.name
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
    config + "  </object>\n"
}

/// The package's bytes: `objects` as `writer` lays them out.
pub fn package(objects: &[Object], writer: Writer) -> Vec<u8> {
    let numbers = ids(objects);
    let mut resources = String::new();
    let mut items = String::new();
    let mut config = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<config>\n");
    let mut instances = String::new();
    let mut files = Vec::new();
    let mut rels = String::new();
    for (k, (o, (part_ids, object))) in objects.iter().zip(&numbers).enumerate() {
        let backup = k as u32 + 1;
        let file = object_file(writer, o.name, k + 1);
        files.push((
            file.clone(),
            object_model(writer, backup, o.parts, part_ids),
        ));
        rels += &format!(
            " <Relationship Target=\"/{file}\" Id=\"rel-{}\" Type=\"http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel\"/>\n",
            k + 1
        );
        resources += &format!(
            "  <object id=\"{object}\" p:UUID=\"{}\" type=\"model\">\n   <components>\n",
            uuid(backup, OBJECT_UUID)
        );
        for (index, (p, id)) in o.parts.iter().zip(part_ids).enumerate() {
            resources += &format!(
                "    <component p:path=\"/{file}\" objectid=\"{id}\" p:UUID=\"{}\" \
                 transform=\"1 0 0 0 1 0 0 0 1 {} {} {}\"/>\n",
                uuid(index as u32 + (backup << 16), COMPONENT_UUID),
                p.offset.x,
                p.offset.y,
                p.offset.z
            );
        }
        resources += "   </components>\n  </object>\n";
        let flags = match writer {
            Writer::OrcaExact => " printable=\"1\" auto_drop=\"0\"",
            Writer::Bambu | Writer::Orca => "",
        };
        items += &format!(
            "  <item objectid=\"{object}\" p:UUID=\"{}\" transform=\"1 0 0 0 1 0 0 0 1 {} {} {}\"{flags}/>\n",
            uuid(*object, ITEM_UUID),
            o.at.x,
            o.at.y,
            o.at.z
        );
        config += &object_config(o.name, *object, o.parts, part_ids);
        instances += &format!(
            "    <model_instance>\n      <metadata key=\"object_id\" value=\"{object}\"/>\n      \
             <metadata key=\"instance_id\" value=\"0\"/>\n    </model_instance>\n"
        );
    }
    let root = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<model unit=\"millimeter\" xml:lang=\"en-US\" {NS}>\n \
         <metadata name=\"Application\">BambuStudio-02.01.00.00</metadata>\n \
         <metadata name=\"BambuStudio:3mfVersion\">1</metadata>\n <resources>\n{resources} </resources>\n \
         <build p:UUID=\"2c7c17d8-22b5-4d84-8835-1976022ea369\">\n{items} </build>\n</model>\n"
    );
    config += &format!(
        "  <plate>\n    <metadata key=\"plater_id\" value=\"1\"/>\n    \
         <metadata key=\"locked\" value=\"false\"/>\n{instances}  </plate>\n  \
         <assemble>\n  </assemble>\n</config>\n"
    );
    let content_types = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<Types xmlns=\"http://schemas.openxmlformats.org/package/2006/content-types\">\n \
         <Default Extension=\"rels\" ContentType=\"application/vnd.openxmlformats-package.relationships+xml\"/>\n \
         <Default Extension=\"model\" ContentType=\"application/vnd.ms-package.3dmanufacturing-3dmodel+xml\"/>\n \
         <Default Extension=\"config\" ContentType=\"text/xml\"/>\n</Types>";
    let package_rels = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">\n \
         <Relationship Target=\"/3D/3dmodel.model\" Id=\"rel-1\" Type=\"http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel\"/>\n</Relationships>";
    let model_rels = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">\n{rels}</Relationships>"
    );
    let mut entries: Vec<(String, String)> = vec![
        ("[Content_Types].xml".into(), content_types.into()),
        ("_rels/.rels".into(), package_rels.into()),
        ("3D/3dmodel.model".into(), root),
        ("3D/_rels/3dmodel.model.rels".into(), model_rels),
    ];
    entries.extend(files);
    entries.push(("Metadata/model_settings.config".into(), config));
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for (entry, data) in &entries {
        w.start_file(entry.as_str(), zip::write::SimpleFileOptions::default())
            .expect("a zip entry");
        w.write_all(data.as_bytes()).expect("write a zip entry");
    }
    w.finish().expect("finish the zip").into_inner()
}
