//! Autocompletion through the binary: `tabby apply` on a cylinder made here, with the
//! demonstrations of the paper's tasks, read back from the report and the 3MF. A ring from
//! two units, a lattice from three, a rotation progression, and the modification task (change
//! the unit's size, keep the pattern).

use crate::common;

use serde_json::{Value, json};
use std::f64::consts::{PI, TAU};
use std::path::Path;
use tabby::io::stl;

/// Radius and height of the cylinder.
const R: f64 = common::CYLINDER_RADIUS;
const H: f64 = common::CYLINDER_HEIGHT;

/// A point on the side at `angle` (radians) and height `z`.
fn at(angle: f64, z: f64) -> Value {
    json!([R * angle.cos(), R * angle.sin(), z])
}

/// Runs `tabby apply` on `model` with one texture, and returns the report.
fn apply(model: &Path, texture: Value) -> Value {
    let hints = json!({ "version": 1, "textures": [texture] });
    std::fs::write(
        tabby::hints::sidecar_path(model),
        serde_json::to_string_pretty(&hints).unwrap(),
    )
    .unwrap();
    let report = common::apply_report(model, &model.with_extension("textured.3mf"));
    assert_eq!(report["verification"][0]["ok"], true);
    report["textures"][0].clone()
}

fn circle(diameter: f64) -> Value {
    json!({ "circle": { "diameter": diameter } })
}

fn vec2(v: &Value) -> [f64; 2] {
    [v[0].as_f64().unwrap(), v[1].as_f64().unwrap()]
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

/// The chart's period `T` and its length.
fn period(t: &Value) -> ([f64; 2], f64) {
    let p = vec2(&t["pattern"]["period"]);
    (p, p[0].hypot(p[1]))
}

/// Each unit's position along the ring, from the first unit the way the pattern's first step
/// goes (which wraps: it is `T / n`), in `[0, |T|)`; and across it.
fn along_and_across(t: &Value) -> Vec<(f64, f64)> {
    let (_, len) = period(t);
    let step = vec2(&t["pattern"]["steps"][0]);
    let norm = step[0].hypot(step[1]);
    let d = [step[0] / norm, step[1] / norm];
    let units = t["units"].as_array().unwrap();
    let first = vec2(&units[0]["uv"]);
    units
        .iter()
        .map(|u| {
            let c = vec2(&u["uv"]);
            let (x, y) = (c[0] - first[0], c[1] - first[1]);
            ((x * d[0] + y * d[1]).rem_euclid(len), -x * d[1] + y * d[0])
        })
        .collect()
}

/// The angle about the cylinder's axis of each footprint's centre, per unit.
fn footprint_angles(t: &Value) -> Vec<f64> {
    let n = t["units"].as_array().unwrap().len();
    let mut angles = vec![f64::NAN; n];
    for fp in t["footprints"].as_array().unwrap() {
        let c = &fp["center"];
        for u in fp["units"].as_array().unwrap() {
            angles[u.as_u64().unwrap() as usize] = f(&c[1]).atan2(f(&c[0]));
        }
    }
    angles
}

/// A disc's area on the 96-gon: the chord's sag shrinks it by well under a per cent.
fn disc_area(diameter: f64) -> f64 {
    PI * diameter * diameter / 4.0
}

#[test]
fn two_units_on_the_side_make_one_seamless_ring() {
    let dir = tempfile::tempdir().unwrap();
    let model = common::write_cylinder(dir.path(), "can", 24);
    // 7 mm apart on a side 94.2 mm round: 13.46 units, snapped to 13. The first unit (angles
    // -0.11 to 0.15) straddles the vertex column at 2π/96, where this side's chart has its
    // seam.
    let spacing = 7.0;
    let t = apply(
        &model,
        json!({
            "element": { "shape": circle(4.0), "kind": "bump", "depth": 0.6 },
            "demonstration": [ { "at": at(0.02, 20.0) }, { "at": at(0.02 + spacing / R, 20.0) } ],
            "region": "auto"
        }),
    );
    let pattern = &t["pattern"];
    assert_eq!(pattern["pattern"], "line");
    let (_, around) = period(&t);
    let n = (around / spacing).round() as usize;
    assert_eq!(n, 13);
    assert_eq!(pattern["units"], n);
    assert_eq!(pattern["units_around"], n);
    assert_eq!(pattern["dropped_outside"], 0);
    // The snap is reported: the demonstrated step becomes |T| / n.
    let snap = &pattern["snap"];
    assert_eq!(
        snap["period_in_steps"][0].as_i64().unwrap().unsigned_abs() as usize,
        n
    );
    let from = vec2(&snap["from"][0]);
    let to = vec2(&snap["to"][0]);
    assert!((from[0].hypot(from[1]) - spacing).abs() < 0.05, "{from:?}");
    assert!(
        (to[0].hypot(to[1]) - around / n as f64).abs() < 1e-9,
        "{to:?}"
    );
    assert!(f(&snap["relative_change"]) > 0.0);

    // In the chart: consecutive centres are |T| / n apart, across the seam too.
    let mut along: Vec<f64> = along_and_across(&t).iter().map(|u| u.0).collect();
    along.sort_by(f64::total_cmp);
    let step = around / n as f64;
    let gaps: Vec<f64> = (0..n)
        .map(|k| {
            if k + 1 < n {
                along[k + 1] - along[k]
            } else {
                along[0] + around - along[k]
            }
        })
        .collect();
    for g in &gaps {
        assert!((g - step).abs() < 1e-6, "{gaps:?}");
    }
    // On the surface: one footprint per unit (none split at the seam), evenly round.
    let footprints = t["footprints"].as_array().unwrap();
    assert_eq!(footprints.len(), n);
    let mut angles = footprint_angles(&t);
    angles.sort_by(f64::total_cmp);
    for k in 0..n {
        let gap = (angles[(k + 1) % n] - angles[k]).rem_euclid(TAU);
        assert!((gap - TAU / n as f64).abs() < 2e-3, "gap {k}: {gap}");
    }
    for fp in footprints {
        let area = f(&fp["area"]);
        assert!(
            (area - disc_area(4.0)).abs() < 0.01 * disc_area(4.0),
            "{area}"
        );
    }
}

#[test]
fn three_units_make_a_lattice_over_the_whole_side() {
    let dir = tempfile::tempdir().unwrap();
    let model = common::write_cylinder(dir.path(), "can", 24);
    let (spacing, diameter) = (7.0, 4.0);
    let t = apply(
        &model,
        json!({
            "element": { "shape": circle(diameter), "kind": "bump", "depth": 0.6 },
            "demonstration": [
                { "at": at(0.3, 20.0) },
                { "at": at(0.3 + spacing / R, 20.0) },
                { "at": at(0.3, 20.0 + spacing) }
            ],
            "region": "auto",
            "edge": "whole"
        }),
    );
    assert_eq!(t["pattern"]["pattern"], "grid");
    let (_, around) = period(&t);
    let per_ring = (around / spacing).round() as usize;
    assert_eq!(t["pattern"]["units_around"], per_ring);
    // Rings 7 mm apart from z = 20 whose whole units fit on the 40 mm side: z = 6 … 34.
    let rings: Vec<i64> = (-3..=3)
        .filter(|k| {
            let z = 20.0 + spacing * *k as f64;
            z - diameter / 2.0 >= 0.0 && z + diameter / 2.0 <= H
        })
        .collect();
    assert_eq!(rings.len(), 5);
    let units = t["units"].as_array().unwrap();
    assert_eq!(units.len(), rings.len() * per_ring);
    assert_eq!(t["pattern"]["units"], units.len());
    // Each ring (same place across the period) holds a whole ring of units.
    let mut across: Vec<f64> = along_and_across(&t).iter().map(|u| u.1).collect();
    across.sort_by(f64::total_cmp);
    let mut counts: Vec<usize> = Vec::new();
    let mut last = f64::NEG_INFINITY;
    for v in across {
        if v - last > 1.0 {
            counts.push(0);
        }
        *counts.last_mut().unwrap() += 1;
        last = v;
    }
    assert_eq!(counts, vec![per_ring; rings.len()]);
    // The region is the side and nothing else; every unit lies wholly on it, whole-sized, and
    // no two footprints overlap (overlapping units would merge into one footprint).
    assert_eq!(t["region"]["faces"], 96 * 24 * 2);
    let footprints = t["footprints"].as_array().unwrap();
    assert_eq!(footprints.len(), units.len());
    let centres: Vec<[f64; 3]> = footprints
        .iter()
        .map(|fp| {
            assert_eq!(fp["units"].as_array().unwrap().len(), 1);
            let area = f(&fp["area"]);
            assert!(
                (area - disc_area(diameter)).abs() < 0.01 * disc_area(diameter),
                "{area}"
            );
            let c = &fp["center"];
            [f(&c[0]), f(&c[1]), f(&c[2])]
        })
        .collect();
    for c in &centres {
        assert!(
            c[2] - diameter / 2.0 >= 0.0 && c[2] + diameter / 2.0 <= H,
            "{c:?}"
        );
    }
    for (i, a) in centres.iter().enumerate() {
        for b in &centres[i + 1..] {
            let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
            assert!(d > diameter, "footprints {a:?} and {b:?} are {d} apart");
        }
    }
}

#[test]
fn a_rotation_step_of_fifteen_degrees_continues_around_the_ring() {
    let dir = tempfile::tempdir().unwrap();
    let model = common::write_cylinder(dir.path(), "can", 24);
    let spacing = 7.0;
    let t = apply(
        &model,
        json!({
            "element": {
                "shape": { "rect": { "width": 5, "height": 2 } },
                "kind": "bump",
                "depth": 0.5
            },
            "demonstration": [
                { "at": at(1.0, 20.0), "rotation": 0 },
                { "at": at(1.0 + spacing / R, 20.0), "rotation": 15 }
            ],
            "region": "auto"
        }),
    );
    assert_eq!(vec2(&t["pattern"]["rotation_step_degrees"]), [15.0, 0.0]);
    let n = t["units"].as_array().unwrap().len();
    assert_eq!(n, 13);
    // In order around from the first unit, each turns 15° more than the one before.
    let along = along_and_across(&t);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| along[a].0.total_cmp(&along[b].0));
    let units = t["units"].as_array().unwrap();
    assert_eq!(units[order[0]]["demonstrated"], 0);
    assert_eq!(units[order[1]]["demonstrated"], 1);
    for (k, &u) in order.iter().enumerate() {
        let rotation = f(&units[u]["rotation"]);
        assert!(
            (rotation - 15.0 * k as f64).abs() < 1e-9,
            "unit {k} around: {rotation}°"
        );
    }
    // 13 · 15° is no whole turn: the report says where the progression breaks.
    let notes = t["pattern"]["notes"].as_array().unwrap();
    assert!(
        notes.iter().any(|n| n
            .as_str()
            .unwrap()
            .contains("breaks just before the first unit")),
        "{notes:?}"
    );
}

#[test]
fn resizing_the_unit_keeps_the_pattern_and_scales_the_footprints() {
    let dir = tempfile::tempdir().unwrap();
    let model = common::write_cylinder(dir.path(), "can", 24);
    let texture = |diameter: f64| {
        json!({
            "element": { "shape": circle(diameter), "kind": "bump", "depth": 0.6 },
            "demonstration": [
                { "at": at(0.3, 20.0) },
                { "at": at(0.3 + 7.0 / R, 20.0) },
                { "at": at(0.3, 27.0) }
            ],
            "region": "auto"
        })
    };
    let small = apply(&model, texture(4.0));
    let large = apply(&model, texture(5.5));
    let (a, b) = (
        small["units"].as_array().unwrap(),
        large["units"].as_array().unwrap(),
    );
    assert_eq!(a.len(), b.len());
    assert_eq!(small["pattern"]["steps"], large["pattern"]["steps"]);
    for (u, v) in a.iter().zip(b) {
        let (p, q) = (vec2(&u["uv"]), vec2(&v["uv"]));
        assert!((p[0] - q[0]).abs() < 1e-9 && (p[1] - q[1]).abs() < 1e-9);
        assert_eq!(u["rotation"], v["rotation"]);
    }
    let ratio = (5.5f64 / 4.0).powi(2);
    let (fa, fb) = (
        small["footprints"].as_array().unwrap(),
        large["footprints"].as_array().unwrap(),
    );
    assert_eq!(fa.len(), fb.len());
    for (x, y) in fa.iter().zip(fb) {
        assert_eq!(x["units"], y["units"]);
        let r = f(&y["area"]) / f(&x["area"]);
        assert!((r - ratio).abs() < 0.01 * ratio, "area ratio {r}");
        // The centroid of a larger patch sits a little deeper under the curved side.
        let (c, d) = (&x["center"], &y["center"]);
        let gap = (0..3)
            .map(|k| (f(&c[k]) - f(&d[k])).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(gap < 0.1, "centres {c} and {d}");
    }
}

#[test]
fn a_ring_on_a_frustum_keeps_its_demonstration_wherever_it_is_shown() {
    // A frustum (r 10 at z 0 to r 5 at z 15, capped) is charted with a real cut, which no unit
    // may cross: the cut keeps away from the demonstration, so two units shown at any angle
    // make a ring whose only gap is at the far side.
    let dir = tempfile::tempdir().unwrap();
    let mut profile = vec![(0.0, 0.0)];
    profile.extend((0..=8).map(|k| (10.0 - 5.0 * k as f64 / 8.0, 15.0 * k as f64 / 8.0)));
    profile.push((0.0, 15.0));
    let model = dir.path().join("frustum.stl");
    let mesh = common::revolve(&profile, 96);
    std::fs::write(&model, stl::write_binary(&mesh, "frustum")).unwrap();
    let r = 7.5; // the radius at z = 7.5
    for degrees in [0.0f64, 80.0, 200.0, 310.0] {
        let (a, b) = (degrees.to_radians(), (degrees + 18.0).to_radians());
        let t = apply(
            &model,
            json!({
                "element": { "shape": circle(1.2), "kind": "bump", "depth": 0.3 },
                "demonstration": [
                    { "at": [r * a.cos(), r * a.sin(), 7.5] },
                    { "at": [r * b.cos(), r * b.sin(), 7.5] }
                ],
                "region": { "smooth": { "max_angle": 30 } }
            }),
        );
        let around = 20; // 360° / 18°
        let n = t["units"].as_array().unwrap().len();
        assert!(
            n + 1 >= around && n <= around,
            "at {degrees}°: {n} units of {around} around"
        );
    }
}
