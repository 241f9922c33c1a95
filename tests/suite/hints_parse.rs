//! Hints files that must be accepted: every option spelling of the format, their defaults,
//! unit conversion, and agreement with the published JSON Schema.

use crate::common;

use glam::{DVec2, DVec3};
use std::path::Path;
use std::process::Command;
use tabby::hints::{
    self, Count, Edge, Hints, Kind, LengthUnit, ObjectRef, Pattern, Profile, Region, Shape, Space,
};
use tabby::io::{Format, Unit};
use tabby::vocab::Vocabulary;

/// The example of the format's documentation, verbatim.
const DOC_EXAMPLE: &str = r#"{
  "version": 1,
  "units": "mm",
  "textures": [
    {
      "object": "grip",
      "element": {
        "shape": { "circle": { "diameter": 3 } },
        "kind": "bump",
        "depth": 1.0,
        "profile": "flat",
        "rotation": 0
      },
      "demonstration": [
        { "at": [0.0, 12.0, 10.0] },
        { "at": [0.0, 12.0, 15.0] },
        { "at": [4.1, 11.3, 10.0], "rotation": 0, "scale": 1.0 }
      ],
      "stroke": null,
      "pattern": "auto",
      "region": "auto",
      "edge": "whole"
    }
  ]
}"#;

/// The smallest valid file: everything else takes its default.
const MINIMAL: &str = r#"{"version": 1, "textures": [{
  "element": {"shape": {"circle": {"diameter": 2}}, "depth": 0.5},
  "demonstration": [{"at": [1, 2, 3]}]
}]}"#;

/// Every other spelling, with extension keys at several levels.
const EVERYTHING: &str = r#"{
  "$schema": "https://example.invalid/tabby-hints-v1.schema.json",
  "x-editor": {"anything": [1, 2, 3]},
  "version": 1,
  "units": "cm",
  "model_units": "inch",
  "textures": [
    {
      "x-note": "rounded tiles in a grid",
      "object": 2,
      "element": {"shape": {"rect": {"width": 2, "height": 1, "corner_radius": 0.25}},
                  "kind": "emboss", "depth": 0.1, "profile": "chamfer", "rotation": 15},
      "demonstration": [{"at": [0, 0, 0]}, {"at": [3, 0, 0], "rotation": 15, "scale": 1.5},
                        {"at": [0, 3, 0], "x-tag": true}],
      "space": "build",
      "pattern": "grid",
      "count": [4, 3],
      "region": {"within": {"center": [1, 1, 1], "radius": 10}},
      "edge": "clip",
      "strict": true
    },
    {
      "element": {"shape": {"polygon": {"sides": 6, "diameter": 1}}, "depth": 0.2,
                  "profile": "dome"},
      "demonstration": [{"at": [0, 0, 1]}, {"at": [0, 1, 1]}],
      "pattern": "line",
      "count": [5],
      "region": {"smooth": {"max_angle": 45}}
    },
    {
      "element": {"shape": {"star": {"points": 5, "outer": 2, "inner": 1}}, "depth": 0.3,
                  "profile": "cone"},
      "demonstration": [{"at": [0, 0, 1]}, {"at": [0, 1, 1]}],
      "stroke": [[0, 0, 1], [0, 5, 1], [2, 8, 1]],
      "pattern": "stroke",
      "region": "all"
    },
    {
      "element": {"shape": {"points": {"outer": [[-1, -1], [1, -1], [1, 1], [-1, 1]],
                                       "holes": [[[-0.5, -0.5], [-0.5, 0.5], [0.5, 0.5], [0.5, -0.5]]]}},
                  "kind": "hole"},
      "demonstration": [{"at": [0, 0, 1]}],
      "pattern": "single",
      "region": {"faces": [0, 1, 2, 7]}
    },
    {
      "element": {"shape": {"svg": {"file": "leaf.svg", "width": 1.2}}, "depth": 0.1},
      "demonstration": [{"at": [0, 0, 1]}, {"at": [0, 1, 1]}],
      "pattern": "scatter",
      "count": [40],
      "region": {"auto": {"radius": 6}}
    },
    {
      "object": "lid",
      "element": {"shape": {"circle": {"diameter": 1}, "x-why": "round"}, "depth": 0.1},
      "demonstration": [{"at": [0, 0, 1]}],
      "region": {"smooth": {}}
    }
  ]
}"#;

/// Every example the tests accept, with a name.
const EXAMPLES: [(&str, &str); 3] = [
    ("documentation", DOC_EXAMPLE),
    ("minimal", MINIMAL),
    ("everything", EVERYTHING),
];

fn parse(text: &str) -> Hints {
    hints::parse(text, Path::new("part.tabby.json")).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn documentation_example() {
    let h = parse(DOC_EXAMPLE);
    assert_eq!(h.units, LengthUnit::Millimeter);
    assert_eq!(h.textures.len(), 1);
    let t = &h.textures[0];
    assert_eq!(t.object, Some(ObjectRef::Name("grip".into())));
    assert_eq!(t.element.shape, Shape::Circle { diameter: 3.0 });
    assert_eq!(
        (t.element.kind, t.element.depth, t.element.profile),
        (Kind::Bump, 1.0, Profile::Flat)
    );
    assert_eq!(t.demonstration.len(), 3);
    assert_eq!(t.demonstration[2].at, DVec3::new(4.1, 11.3, 10.0));
    assert_eq!(t.stroke, None);
    assert_eq!(t.pattern, Pattern::Auto);
    assert_eq!(t.region, Region::Auto { radius: None });
    assert_eq!(t.edge, Edge::Whole);
}

#[test]
fn defaults() {
    let h = parse(MINIMAL);
    assert_eq!(h.units, LengthUnit::Millimeter);
    assert_eq!(h.model_units, None);
    assert!(h.extensions.is_empty());
    let t = &h.textures[0];
    assert_eq!(t.object, None);
    assert_eq!(t.element.kind, Kind::Bump);
    assert_eq!(t.element.profile, Profile::Flat);
    assert_eq!(t.element.rotation, 0.0);
    assert_eq!(t.demonstration[0].rotation, 0.0);
    assert_eq!(t.demonstration[0].scale, 1.0);
    assert_eq!(t.space, Space::Object);
    assert_eq!(t.pattern, Pattern::Auto);
    assert_eq!(t.count, None);
    assert_eq!(t.region, Region::Auto { radius: None });
    assert_eq!(t.edge, Edge::Whole);
    assert!(!t.strict);
}

#[test]
fn every_spelling() {
    let h = parse(EVERYTHING);
    assert_eq!(h.units, LengthUnit::Centimeter);
    assert_eq!(h.model_units, Some(LengthUnit::Inch));
    assert_eq!(
        h.extensions.keys().collect::<Vec<_>>(),
        ["$schema", "x-editor"]
    );
    let [grid, line, stroke, hole, svg, smooth] = h.textures.as_slice() else {
        panic!("six textures")
    };
    assert_eq!(grid.object, Some(ObjectRef::Id(2)));
    assert_eq!(
        grid.element.shape,
        Shape::Rect {
            width: 2.0,
            height: 1.0,
            corner_radius: 0.25
        }
    );
    assert_eq!(grid.element.kind, Kind::Emboss);
    assert_eq!(grid.element.profile, Profile::Chamfer);
    assert_eq!(grid.element.rotation, 15.0);
    assert_eq!(grid.demonstration[1].scale, 1.5);
    assert_eq!(grid.space, Space::Build);
    assert_eq!(grid.pattern, Pattern::Grid);
    assert_eq!(grid.count, Some(Count::Grid(4, 3)));
    assert_eq!(
        grid.region,
        Region::Within {
            center: DVec3::ONE,
            radius: 10.0
        }
    );
    assert_eq!(grid.edge, Edge::Clip);
    assert!(grid.strict);
    assert!(!line.strict);
    assert_eq!(
        line.element.shape,
        Shape::Polygon {
            sides: 6,
            diameter: 1.0
        }
    );
    assert_eq!(line.element.profile, Profile::Dome);
    assert_eq!(line.count, Some(Count::Along(5)));
    assert_eq!(line.region, Region::Smooth { max_angle: 45.0 });
    assert_eq!(stroke.element.profile, Profile::Cone);
    assert_eq!(stroke.stroke.as_ref().map(Vec::len), Some(3));
    assert_eq!(stroke.region, Region::All);
    assert_eq!(hole.element.kind, Kind::Hole);
    assert_eq!(hole.element.depth, 0.0);
    assert_eq!(hole.pattern, Pattern::Single);
    assert_eq!(hole.region, Region::Faces(vec![0, 1, 2, 7]));
    let Shape::Points { outer, holes } = &hole.element.shape else {
        panic!("points")
    };
    assert_eq!(outer[1], DVec2::new(1.0, -1.0));
    assert_eq!(holes.len(), 1);
    assert_eq!(
        svg.element.shape,
        Shape::Svg {
            file: "leaf.svg".into(),
            width: 1.2
        }
    );
    assert_eq!(svg.pattern, Pattern::Scatter);
    assert_eq!(svg.region, Region::Auto { radius: Some(6.0) });
    assert_eq!(smooth.object, Some(ObjectRef::Name("lid".into())));
    assert_eq!(smooth.region, Region::Smooth { max_angle: 30.0 });
}

#[test]
fn conversion_to_the_model_unit() {
    let h = parse(EVERYTHING);
    // STL and OBJ take model_units; a 3MF its own unit.
    assert_eq!(
        h.model_unit(Format::Stl, Unit::Millimeter).ok(),
        Some(Unit::Inch)
    );
    assert!(h.model_unit(Format::ThreeMf, Unit::Meter).is_err());
    let mm = h.in_unit(Unit::Millimeter);
    assert_eq!(mm.units, LengthUnit::Millimeter);
    let grid = &mm.textures[0];
    assert_eq!(grid.demonstration[1].at, DVec3::new(30.0, 0.0, 0.0));
    assert_eq!(grid.element.depth, 1.0);
    assert_eq!(grid.element.rotation, 15.0, "angles are not lengths");
    assert_eq!(grid.demonstration[1].scale, 1.5, "scales are not lengths");
    assert_eq!(
        grid.element.shape,
        Shape::Rect {
            width: 20.0,
            height: 10.0,
            corner_radius: 2.5
        }
    );
    assert_eq!(
        grid.region,
        Region::Within {
            center: DVec3::splat(10.0),
            radius: 100.0
        }
    );
    assert_eq!(
        mm.textures[2].stroke.as_ref().map(|s| s[2]),
        Some(DVec3::new(20.0, 80.0, 10.0))
    );
    assert_eq!(mm.textures[3].region, Region::Faces(vec![0, 1, 2, 7]));
    assert_eq!(mm.textures[4].region, Region::Auto { radius: Some(60.0) });
    // cm to inch: 1 cm = 1/2.54 inch.
    let inch = h.in_unit(Unit::Inch);
    let x = inch.textures[0].demonstration[1].at.x;
    assert!((x - 3.0 / 2.54).abs() < 1e-12, "{x}");
    // Without model_units, an STL is in mm.
    let minimal = parse(MINIMAL);
    assert_eq!(
        minimal.model_unit(Format::Obj, Unit::Millimeter).ok(),
        Some(Unit::Millimeter)
    );
    assert_eq!(
        minimal.model_unit(Format::ThreeMf, Unit::Micron).ok(),
        Some(Unit::Micron)
    );
    assert_eq!(minimal.in_unit(Unit::Millimeter), minimal);
}

#[test]
fn every_unit_name() {
    for &(unit, name) in LengthUnit::ALL {
        let text = MINIMAL.replacen(
            "\"version\": 1",
            &format!("\"version\": 1, \"units\": \"{name}\""),
            1,
        );
        let h = parse(&text);
        assert_eq!(h.units, unit);
        assert_eq!(unit.name(), name);
        let at = h.in_unit(Unit::Millimeter).textures[0].demonstration[0].at;
        assert!((at.x - unit.unit().in_mm()).abs() < 1e-12 * unit.unit().in_mm());
    }
}

#[test]
fn the_hash_is_sha256_of_the_text() {
    let h = parse(MINIMAL);
    assert_eq!(h.hash, hints::hash(MINIMAL));
    assert_eq!(h.hash.len(), 64);
    // The SHA-256 of "abc" (FIPS 180-2, appendix B.1).
    assert_eq!(
        hints::hash("abc"),
        "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
    );
    assert_ne!(
        parse(&MINIMAL.replace("[1, 2, 3]", "[1, 2, 4]")).hash,
        h.hash
    );
}

#[test]
fn sidecar_and_read_path() {
    assert_eq!(
        hints::sidecar_path(Path::new("models/part.stl")),
        Path::new("models/part.tabby.json")
    );
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("part.tabby.json");
    std::fs::write(&path, MINIMAL).expect("write");
    let h = hints::read_path(&path).expect("reads");
    assert_eq!(h.path, path);
    assert!(matches!(
        hints::read_path(&dir.path().join("none.tabby.json")),
        Err(hints::HintsError::Io { .. })
    ));
}

/// Runs Python's `jsonschema` (draft 2020-12) on each instance; returns one verdict each:
/// `None` if valid, else the validator's message.
fn validate_with_schema(instances: &[&str]) -> Option<Vec<Option<String>>> {
    let python = common::python_with(&["jsonschema"])?;
    let dir = tempfile::tempdir().expect("temp dir");
    let schema = dir.path().join("schema.json");
    std::fs::write(&schema, hints::json_schema().to_string()).expect("write schema");
    let mut args = vec![schema.display().to_string()];
    for (i, text) in instances.iter().enumerate() {
        let p = dir.path().join(format!("{i}.json"));
        std::fs::write(&p, text).expect("write instance");
        args.push(p.display().to_string());
    }
    let script = r#"
import json, sys, jsonschema
schema = json.load(open(sys.argv[1]))
jsonschema.Draft202012Validator.check_schema(schema)
v = jsonschema.Draft202012Validator(schema)
for p in sys.argv[2:]:
    errors = sorted(v.iter_errors(json.load(open(p))), key=lambda e: list(e.path))
    print(json.dumps(None if not errors else errors[0].message))
"#;
    let out = Command::new(python)
        .arg("-c")
        .arg(script)
        .args(&args)
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let verdicts = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str::<Option<String>>(l).expect("a verdict"))
        .collect();
    Some(verdicts)
}

#[test]
fn schema_accepts_every_example() {
    let texts: Vec<&str> = EXAMPLES.iter().map(|(_, t)| *t).collect();
    let Some(verdicts) = validate_with_schema(&texts) else {
        return;
    };
    for ((name, _), verdict) in EXAMPLES.iter().zip(&verdicts) {
        assert_eq!(verdict, &None, "example {name}");
    }
    assert_eq!(verdicts.len(), EXAMPLES.len());
}

#[test]
fn schema_rejects_what_the_reader_rejects() {
    // Each is a small edit of MINIMAL that the reader refuses; the schema must too.
    let bad = [
        MINIMAL.replace("\"depth\"", "\"dept\""),
        MINIMAL.replace("\"at\"", "\"x_at\""),
        MINIMAL.replace("\"version\": 1", "\"version\": 1, \"extra\": 0"),
        MINIMAL.replace("\"circle\"", "\"circel\""),
        MINIMAL.replace("\"diameter\": 2", "\"diameter\": 2, \"radius\": 1"),
        MINIMAL.replace("\"version\": 1", "\"version\": 2"),
        MINIMAL.replace("\"depth\": 0.5", "\"depth\": 0"),
        MINIMAL.replace("\"depth\": 0.5", "\"depth\": 0.5, \"kind\": \"bumpy\""),
        MINIMAL.replace("[1, 2, 3]", "[1, 2]"),
        MINIMAL.replace("{\"at\": [1, 2, 3]}", ""),
        MINIMAL.replace("\"depth\": 0.5", "\"depth\": \"0.5\""),
        MINIMAL.replace("}]}", ", \"region\": {\"smooth\": {\"max_angle\": 181}}}]}"),
        MINIMAL.replace("}]}", ", \"region\": {\"faces\": [1], \"all\": {}}}]}"),
        MINIMAL.replace("}]}", ", \"count\": [0]}]}"),
    ];
    for text in &bad {
        assert!(
            hints::parse(text, Path::new("bad.json")).is_err(),
            "the reader accepts {text}"
        );
    }
    let texts: Vec<&str> = bad.iter().map(String::as_str).collect();
    let Some(verdicts) = validate_with_schema(&texts) else {
        return;
    };
    for (text, verdict) in texts.iter().zip(&verdicts) {
        assert!(verdict.is_some(), "the schema accepts {text}");
    }
}

#[test]
fn schema_is_closed_but_allows_extensions() {
    let schema = hints::json_schema();
    assert_eq!(schema["additionalProperties"], false);
    assert!(schema["patternProperties"]["^x-"].is_object());
    assert!(schema["properties"]["$schema"].is_object());
    assert_eq!(
        schema["required"],
        serde_json::json!(["version", "textures"])
    );
}

#[test]
fn tabby_schema_prints_the_schema() {
    let out = common::tabby().arg("schema").output().expect("tabby runs");
    assert_eq!(out.status.code(), Some(0));
    let printed: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(printed, hints::json_schema());
}

#[test]
fn largest_points_shape_is_accepted() {
    let n = hints::MAX_RING_VERTICES;
    let ring: Vec<String> = (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            format!("[{}, {}]", a.cos(), a.sin())
        })
        .collect();
    let text = MINIMAL.replace(
        "{\"circle\": {\"diameter\": 2}}",
        &format!("{{\"points\": {{\"outer\": [{}]}}}}", ring.join(", ")),
    );
    let start = std::time::Instant::now();
    let h = parse(&text);
    eprintln!("{n} vertices checked in {:?}", start.elapsed());
    let Shape::Points { outer, .. } = &h.textures[0].element.shape else {
        panic!("points")
    };
    assert_eq!(outer.len(), n);
}
