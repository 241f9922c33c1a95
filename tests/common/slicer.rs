//! Slicer fixtures: a PrusaSlicer project made from a model and its hints (the hints moved
//! into the project's frame), and slicing with `prusa-slicer --export-gcode` on a
//! two-extruder printer made in the test, read back layer by layer.

use serde_json::Value;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;
use tabby::io::threemf;
use tabby::mesh::Mesh;

/// Makes `dir/NAME.3mf` from `model` with `prusa-slicer --export-3mf`, and writes beside it
/// `hints` with every point moved by the shift PrusaSlicer gave the object (the difference
/// between the project's object and the model's bounding boxes). Returns the project's path.
pub fn prusa_project(prusa: &Path, model: &Path, hints: &Value, dir: &Path, name: &str) -> PathBuf {
    let project = dir.join(format!("{name}.3mf"));
    super::prusa_export_3mf(prusa, model, &project);
    let read = tabby::io::read_path(model).expect("read the model");
    let before = read.objects[0].mesh.bounds();
    let package = threemf::read(&std::fs::read(&project).unwrap()).expect("read the project");
    let (id, _, _) = package.objects()[0];
    let after = package
        .object_mesh(id)
        .expect("the project's object")
        .bounds();
    let shift = after.min - before.min;
    let mut hints = hints.clone();
    for texture in hints["textures"].as_array_mut().expect("textures") {
        for unit in texture["demonstration"]
            .as_array_mut()
            .expect("demonstration")
        {
            let at = &mut unit["at"];
            let p: Vec<f64> = at
                .as_array()
                .expect("a point")
                .iter()
                .map(|c| c.as_f64().unwrap())
                .collect();
            *at = serde_json::json!([p[0] + shift.x, p[1] + shift.y, p[2] + shift.z]);
        }
    }
    std::fs::write(
        tabby::hints::sidecar_path(&project),
        serde_json::to_string_pretty(&hints).unwrap(),
    )
    .unwrap();
    project
}

/// The layer height (and first layer height) of [`slice_two_extruders`], in millimetres.
pub const LAYER_HEIGHT: f64 = 0.2;

/// One layer of a G-code file.
#[derive(Clone, Debug)]
pub struct Layer {
    /// The top of the layer above the bed (PrusaSlicer's `;Z:`).
    pub z: f64,
    /// The tools that extrude on it (`T0` is 0).
    pub tools: BTreeSet<u32>,
}

/// Slices `input` with `prusa-slicer --export-gcode` for a printer of two extruders (0.4 mm
/// nozzles, [`LAYER_HEIGHT`] layers, relative E, no wipe tower, skirt or brim), and reads the
/// G-code's layers: which tools extrude on each. Panics unless PrusaSlicer writes G-code.
pub fn slice_two_extruders(prusa: &Path, input: &Path, dir: &Path) -> Vec<Layer> {
    let ini = dir.join("two-extruders.ini");
    std::fs::write(
        &ini,
        format!(
            "nozzle_diameter = 0.4,0.4\nextruder_offset = 0x0,0x0\n\
             layer_height = {LAYER_HEIGHT}\nfirst_layer_height = {LAYER_HEIGHT}\n\
             use_relative_e_distances = 1\nwipe_tower = 0\nskirts = 0\nbrim_width = 0\n\
             ooze_prevention = 0\n"
        ),
    )
    .unwrap();
    let gcode = dir.join(format!(
        "{}.gcode",
        input.file_stem().unwrap().to_string_lossy()
    ));
    let run = Command::new(prusa)
        .arg("--export-gcode")
        .arg("--load")
        .arg(&ini)
        .arg("-o")
        .arg(&gcode)
        .arg(input)
        .output()
        .expect("run prusa-slicer");
    assert!(
        gcode.is_file(),
        "prusa-slicer wrote no G-code: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    read_layers(&std::fs::read_to_string(&gcode).unwrap())
}

/// The layers of PrusaSlicer's G-code with relative E: each `;Z:` comment after a
/// `;LAYER_CHANGE` starts one; a `G1` move in X or Y with a positive `E` extrudes with the
/// current tool (`Tn` changes it).
pub fn read_layers(gcode: &str) -> Vec<Layer> {
    let mut layers: Vec<Layer> = Vec::new();
    let mut tool = 0u32;
    let mut changing = false;
    for line in gcode.lines() {
        let line = line.trim();
        if line == ";LAYER_CHANGE" {
            changing = true;
            continue;
        }
        if let Some(z) = line.strip_prefix(";Z:")
            && changing
        {
            let z = z.parse().expect("a layer's ;Z: is a number");
            layers.push(Layer {
                z,
                tools: BTreeSet::new(),
            });
            changing = false;
            continue;
        }
        let code = line.split(';').next().unwrap_or("").trim();
        if let Some(t) = code.strip_prefix('T')
            && let Ok(t) = t.parse()
        {
            tool = t;
            continue;
        }
        let mut words = code.split_whitespace();
        if words.next() != Some("G1") {
            continue;
        }
        let mut moves = false;
        let mut e = 0.0;
        for w in words {
            match w.as_bytes().first() {
                Some(b'X' | b'Y') => moves = true,
                Some(b'E') => e = w[1..].parse().unwrap_or(0.0),
                _ => {}
            }
        }
        if moves
            && e > 0.0
            && let Some(layer) = layers.last_mut()
        {
            layer.tools.insert(tool);
        }
    }
    layers
}

/// The layers of `layers` whose mid-heights (the planes PrusaSlicer slices at) lie where at which `mesh`, placed
/// `mesh`, shifted down by `floor` (the object's lowest point, which PrusaSlicer puts on
/// the bed), has a triangle crossing the plane.
pub fn layers_cut(mesh: &Mesh, floor: f64, layers: &[Layer]) -> BTreeSet<usize> {
    let spans: Vec<(f64, f64)> = mesh
        .triangles
        .iter()
        .map(|t| {
            let z = t.map(|v| mesh.positions[v as usize].z - floor);
            (z[0].min(z[1]).min(z[2]), z[0].max(z[1]).max(z[2]))
        })
        .collect();
    let mut below = 0.0;
    let mut cut = BTreeSet::new();
    for (k, l) in layers.iter().enumerate() {
        let mid = (below + l.z) / 2.0;
        if spans.iter().any(|&(lo, hi)| lo < mid && mid < hi) {
            cut.insert(k);
        }
        below = l.z;
    }
    cut
}
