//! Demonstrations of a lattice for the benchmarks: three units and their hints.

use serde_json::{Value, json};
use tabby::mesh::Vec3;

/// A lattice of `element` from three demonstrated units.
pub fn lattice_hints(element: Value, points: [Vec3; 3], region: Value) -> Value {
    json!({
        "version": 1,
        "units": "mm",
        "textures": [{
            "element": element,
            "demonstration": points.iter().map(|p| json!({ "at": p.to_array() })).collect::<Vec<_>>(),
            "region": region
        }]
    })
}

/// Three points on a cylinder of radius `r` about z: at height `z`, `up` above it, and
/// `around` the side (an arc) and half of `up` above it.
pub fn on_cylinder(r: f64, z: f64, up: f64, around: f64) -> [Vec3; 3] {
    let a = around / r;
    [
        Vec3::new(r, 0.0, z),
        Vec3::new(r, 0.0, z + up),
        Vec3::new(r * a.cos(), r * a.sin(), z + up / 2.0),
    ]
}
