//! Every unit at its true size on closed, strongly curved shapes that no one here made:
//! PrusaSlicer's gallery sphere and torus (Debian's `prusa-slicer`, `shapes/*.stl`), textured
//! all over (`region: all`) from three demonstrated units. Their charts stretch by a factor of
//! two and more; each unit is laid by a map of its own surroundings, so every footprint's area
//! on the surface must be within ±2% of the unit's own, and the output a valid solid.

use crate::common;
use serde_json::json;
use std::path::Path;

/// The area of a circle unit as tabby flattens it.
fn circle_area(diameter: f64) -> f64 {
    let shape = tabby::hints::Shape::Circle { diameter };
    tabby::shape::area(&tabby::shape::polygons(&shape, Path::new("."), 0.01).unwrap())
}

/// Textures the gallery shape `name` all over with circles of `diameter` demonstrated at
/// `points`, and checks every footprint; returns the number of units.
fn all_over(name: &str, diameter: f64, points: [[f64; 3]; 3]) -> Option<usize> {
    let texture = common::textured_gallery_shape(
        name,
        json!({
            "element": {
                "shape": { "circle": { "diameter": diameter } },
                "kind": "bump",
                "depth": 0.4
            },
            "demonstration": points.map(|p| json!({ "at": p })),
            "region": "all"
        }),
    )?;
    let unit = circle_area(diameter);
    let footprints = texture["footprints"].as_array().unwrap();
    let units = texture["units"].as_array().unwrap().len();
    assert_eq!(footprints.len(), units, "{name}: one footprint per unit");
    for f in footprints {
        let a = f["area"].as_f64().unwrap();
        assert!(
            (a / unit - 1.0).abs() < 0.02,
            "{name}: a footprint of {a:.4} for a unit of {unit:.4} at {}",
            f["center"]
        );
    }
    Some(units)
}

#[test]
fn every_unit_on_the_whole_gallery_sphere_is_true_to_size() {
    // The sphere: radius 15.5 about (20, 20, 15.5); its whole-surface chart stretches faces
    // by up to about 2.5 in area.
    let Some(units) = all_over(
        "sphere",
        2.0,
        [[35.5, 20.0, 15.5], [35.2, 23.0, 15.5], [35.2, 20.0, 18.5]],
    ) else {
        return;
    };
    assert!(units > 100, "{units} units");
}

#[test]
fn every_unit_on_the_whole_gallery_torus_is_true_to_size() {
    // The torus: tube radius 2.83 about a circle of radius 11.44 round z; genus 1.
    let Some(units) = all_over(
        "torus",
        1.2,
        [[14.27, 0.0, 2.83], [14.07, 2.2, 2.83], [14.0, 0.0, 4.5]],
    ) else {
        return;
    };
    assert!(units > 100, "{units} units");
}
