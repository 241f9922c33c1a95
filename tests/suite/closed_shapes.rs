//! Two units on a closed shape continue along the surface's geodesic through them, into a ring
//! of a whole number of units round the shape: on PrusaSlicer's gallery sphere a great circle,
//! on its torus the outer equator (24 round for units 15° apart) and the circle round the tube.

use crate::common;
use serde_json::{Value, json};
use std::path::Path;

/// `tabby apply` on the gallery shape `name` with two units of `diameter` at `points` and the
/// default (`auto`) region; the texture's report, after checking the output.
fn two_units(name: &str, diameter: f64, points: [[f64; 3]; 2]) -> Option<Value> {
    common::textured_gallery_shape(
        name,
        json!({
            "element": {
                "shape": { "circle": { "diameter": diameter } },
                "kind": "bump",
                "depth": 0.4
            },
            "demonstration": points.map(|p| json!({ "at": p })),
        }),
    )
}

/// Asserts that `texture` is a whole ring of `around` units, evenly spaced on the surface at
/// about `spacing`, each footprint its unit's size, and returns the centres.
fn assert_ring(texture: &Value, around: i64, spacing: f64, diameter: f64) {
    let pattern = &texture["pattern"];
    assert_eq!(pattern["pattern"], "line", "{pattern}");
    assert_eq!(pattern["units_around"], around, "{pattern}");
    let footprints = texture["footprints"].as_array().unwrap();
    assert_eq!(
        footprints.len() as i64,
        around,
        "one separate footprint per unit"
    );
    let shape = tabby::hints::Shape::Circle { diameter };
    let unit = tabby::shape::area(&tabby::shape::polygons(&shape, Path::new("."), 0.01).unwrap());
    let centres: Vec<[f64; 3]> = (footprints.iter())
        .map(|f| {
            let a = f["area"].as_f64().unwrap();
            assert!((a / unit - 1.0).abs() < 0.02, "footprint {a} of {unit}");
            serde_json::from_value(f["center"].clone()).unwrap()
        })
        .collect();
    for (i, c) in centres.iter().enumerate() {
        let nearest = (centres.iter().enumerate())
            .filter(|&(j, _)| j != i)
            .map(|(_, d)| {
                let v = [c[0] - d[0], c[1] - d[1], c[2] - d[2]];
                (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
            })
            .fold(f64::INFINITY, f64::min);
        // Chords of the surface between neighbours: a little under the spacing along it.
        assert!(
            (nearest / spacing - 1.0).abs() < 0.05,
            "unit {i}: its nearest neighbour is {nearest:.3} away, the spacing {spacing:.3}"
        );
    }
}

#[test]
fn two_units_on_the_gallery_sphere_make_a_great_circle() {
    // Radius 15.5 about (20, 20, 15.5); the units 3 mm apart on its equator.
    let Some(texture) = two_units("sphere", 2.0, [[35.5, 20.0, 15.5], [35.2, 23.0, 15.5]]) else {
        return;
    };
    assert!(
        (texture["region"]["method"].as_str().unwrap()).contains("closed geodesic"),
        "{}",
        texture["region"]
    );
    // 2π · 15.5 / 3 = 32.5: a whole 32 round (the faceted sphere's great circle is 97.3 mm).
    assert_ring(&texture, 32, 3.0, 2.0);
}

#[test]
fn two_units_on_the_gallery_torus_ring_either_of_its_circles() {
    // The outer equator: radius 14.27 round z, the units 15° apart.
    let a = 15f64.to_radians();
    let Some(texture) = two_units(
        "torus",
        1.5,
        [[14.27, 0.0, 2.83], [14.27 * a.cos(), 14.27 * a.sin(), 2.83]],
    ) else {
        return;
    };
    assert_ring(&texture, 24, 3.7, 1.5);
    // Round the tube (radius 2.83 about the circle of radius 11.44), the units 45° apart.
    let b = 45f64.to_radians();
    let Some(texture) = two_units(
        "torus",
        0.8,
        [
            [14.27, 0.0, 2.83],
            [11.44 + 2.83 * b.cos(), 0.0, 2.83 + 2.83 * b.sin()],
        ],
    ) else {
        return;
    };
    assert_ring(&texture, 8, 2.17, 0.8);
}
