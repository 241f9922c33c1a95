//! Hints files that must be refused: one test per kind of bad input, each checking the error
//! variant, its JSON pointer, and its line and column in the text.

use std::path::Path;
use tabby::hints::{self, HintsError, Location};
use tabby::io::{Format, Unit};

/// A valid file, one key per line, which the tests below break one way each.
const BASE: &str = r#"{
  "version": 1,
  "textures": [
    {
      "element": {
        "shape": {"circle": {"diameter": 2}},
        "depth": 0.5
      },
      "demonstration": [
        {"at": [1, 2, 3]}
      ]
    }
  ]
}"#;

fn refuse(text: &str) -> HintsError {
    match hints::parse(text, Path::new("part.tabby.json")) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    }
}

fn location(e: &HintsError) -> (&str, usize, usize) {
    let Location {
        pointer,
        line,
        column,
        ..
    } = e.location().expect("a location");
    (pointer.as_str(), *line, *column)
}

#[test]
fn base_is_valid() {
    assert!(hints::parse(BASE, Path::new("part.tabby.json")).is_ok());
}

#[test]
fn syntax_error_has_serde_positions() {
    let e = refuse(&BASE.replace("\"depth\": 0.5", "\"depth\": 0.5,"));
    assert!(matches!(e, HintsError::Syntax { .. }), "{e}");
    let (_, line, _) = location(&e);
    assert_eq!(line, 8);
    assert!(e.to_string().starts_with("part.tabby.json:8:"), "{e}");
    // A number beyond f64 is a syntax error too, not an infinity.
    let e = refuse(&BASE.replace("0.5", "1e999"));
    assert!(matches!(e, HintsError::Syntax { .. }), "{e}");
}

#[test]
fn duplicate_key() {
    let e = refuse(&BASE.replace("\"depth\": 0.5", "\"depth\": 0.5, \"depth\": 1"));
    assert!(
        matches!(&e, HintsError::DuplicateKey { key, .. } if key == "depth"),
        "{e}"
    );
    assert_eq!(location(&e), ("/textures/0/element/depth", 7, 23));
}

#[test]
fn unknown_key() {
    let e = refuse(&BASE.replace("\"depth\"", "\"dpeth\""));
    let HintsError::UnknownKey { key, expected, .. } = &e else {
        panic!("{e}")
    };
    assert_eq!(key, "dpeth");
    assert!(expected.contains("\"depth\""), "{expected}");
    assert_eq!(location(&e), ("/textures/0/element/dpeth", 7, 9));
    // At the top level, and inside a choice.
    let e = refuse(&BASE.replace("\"version\": 1", "\"version\": 1, \"unit\": \"mm\""));
    assert!(matches!(e, HintsError::UnknownKey { .. }), "{e}");
    let e = refuse(&BASE.replace("\"diameter\": 2", "\"diameter\": 2, \"sides\": 3"));
    assert_eq!(location(&e).0, "/textures/0/element/shape/circle/sides");
    // But extension keys are ignored anywhere.
    let ok = BASE.replace("\"depth\"", "\"x-depth\": 9, \"$schema\": \"s\", \"depth\"");
    assert!(hints::parse(&ok, Path::new("p")).is_ok());
}

#[test]
fn missing_key() {
    let e = refuse(&BASE.replace("\"at\"", "\"x-at\""));
    assert!(
        matches!(&e, HintsError::MissingKey { key: "at", .. }),
        "{e}"
    );
    assert_eq!(location(&e), ("/textures/0/demonstration/0", 10, 9));
    let e = refuse(&BASE.replace("\"version\": 1,", ""));
    assert!(
        matches!(&e, HintsError::MissingKey { key: "version", .. }),
        "{e}"
    );
    // A bump needs a depth; a hole does not.
    let e = refuse(&BASE.replace(",\n        \"depth\": 0.5", ""));
    assert!(
        matches!(&e, HintsError::MissingKey { key: "depth", .. }),
        "{e}"
    );
    let hole = BASE.replace("\"depth\": 0.5", "\"kind\": \"hole\"");
    assert!(hints::parse(&hole, Path::new("p")).is_ok());
}

#[test]
fn wrong_type() {
    let e = refuse(&BASE.replace("0.5", "\"0.5\""));
    let HintsError::WrongType { found, .. } = &e else {
        panic!("{e}")
    };
    assert_eq!(*found, "a string");
    assert_eq!(location(&e), ("/textures/0/element/depth", 7, 18));
    assert!(e.to_string().contains("expected a number"), "{e}");
    let e = refuse(&BASE.replace("[1, 2, 3]", "[1, true, 3]"));
    assert_eq!(location(&e), ("/textures/0/demonstration/0/at/1", 10, 20));
    let e = refuse(
        &BASE
            .replace("\"textures\": [", "\"textures\": {\"a\": ")
            .replace("]\n}", "}\n}"),
    );
    assert!(matches!(e, HintsError::WrongType { .. }), "{e}");
    let e = refuse(&BASE.replace("\"demonstration\"", "\"strict\": 1, \"demonstration\""));
    assert_eq!(location(&e).0, "/textures/0/strict");
    assert!(e.to_string().contains("expected true or false"), "{e}");
}

#[test]
fn unknown_name() {
    let e = refuse(&BASE.replace("\"depth\": 0.5", "\"depth\": 0.5, \"profile\": \"round\""));
    let HintsError::UnknownName {
        found, expected, ..
    } = &e
    else {
        panic!("{e}")
    };
    assert_eq!(found, "round");
    assert!(expected.contains("\"chamfer\""));
    assert_eq!(location(&e).0, "/textures/0/element/profile");
    let e = refuse(&BASE.replace("\"version\": 1", "\"version\": 1, \"units\": \"ft\""));
    assert!(matches!(e, HintsError::UnknownName { .. }), "{e}");
}

#[test]
fn not_one_of() {
    let e = refuse(&BASE.replace(
        "{\"circle\": {\"diameter\": 2}}",
        "{\"circle\": {\"diameter\": 2}, \"rect\": {\"width\": 1, \"height\": 1}}",
    ));
    assert!(matches!(e, HintsError::NotOneOf { .. }), "{e}");
    assert_eq!(location(&e), ("/textures/0/element/shape", 6, 18));
    let e = refuse(&BASE.replace("{\"circle\": {\"diameter\": 2}}", "{}"));
    assert!(matches!(e, HintsError::NotOneOf { .. }), "{e}");
    let e = refuse(
        &BASE
            .replace("\"depth\": 0.5", "\"depth\": 0.5, \"x\": 1")
            .replace(
                "]\n    }\n  ]",
                "],\n      \"region\": {\"x-only\": 1}\n    }\n  ]",
            ),
    );
    assert!(
        matches!(
            e,
            HintsError::UnknownKey { .. } | HintsError::NotOneOf { .. }
        ),
        "{e}"
    );
}

#[test]
fn out_of_range() {
    let cases = [
        (
            "\"depth\": 0.5",
            "\"depth\": 0",
            "/textures/0/element/depth",
        ),
        (
            "\"depth\": 0.5",
            "\"depth\": -1",
            "/textures/0/element/depth",
        ),
        (
            "{\"circle\": {\"diameter\": 2}}",
            "{\"polygon\": {\"sides\": 2, \"diameter\": 2}}",
            "/textures/0/element/shape/polygon/sides",
        ),
        (
            "{\"circle\": {\"diameter\": 2}}",
            "{\"polygon\": {\"sides\": 4.5, \"diameter\": 2}}",
            "/textures/0/element/shape/polygon/sides",
        ),
        (
            "{\"circle\": {\"diameter\": 2}}",
            "{\"star\": {\"points\": 5, \"outer\": 2, \"inner\": 2}}",
            "/textures/0/element/shape/star/inner",
        ),
        (
            "{\"circle\": {\"diameter\": 2}}",
            "{\"rect\": {\"width\": 2, \"height\": 1, \"corner_radius\": 0.6}}",
            "/textures/0/element/shape/rect/corner_radius",
        ),
        (
            "\"diameter\": 2",
            "\"diameter\": 1e300",
            "/textures/0/element/shape/circle/diameter",
        ),
        (
            "{\"at\": [1, 2, 3]}",
            "{\"at\": [1, 2, 3], \"scale\": 0}",
            "/textures/0/demonstration/0/scale",
        ),
        ("\"depth\": 0.5", "\"depth\": 0.5, \"x\": 0", ""),
    ];
    for (from, to, pointer) in cases.iter().filter(|c| !c.2.is_empty()) {
        let e = refuse(&BASE.replace(from, to));
        assert!(matches!(e, HintsError::OutOfRange { .. }), "{to}: {e}");
        assert_eq!(location(&e).0, *pointer, "{to}");
    }
    let with =
        |extra: &str| BASE.replace("]\n    }\n  ]", &format!("],\n      {extra}\n    }}\n  ]"));
    for (extra, pointer) in [
        ("\"count\": [0]", "/textures/0/count/0"),
        ("\"count\": [3, -1]", "/textures/0/count/1"),
        (
            "\"region\": {\"smooth\": {\"max_angle\": 180.5}}",
            "/textures/0/region/smooth/max_angle",
        ),
        (
            "\"region\": {\"smooth\": {\"max_angle\": -1}}",
            "/textures/0/region/smooth/max_angle",
        ),
        (
            "\"region\": {\"within\": {\"center\": [0, 0, 0], \"radius\": -2}}",
            "/textures/0/region/within/radius",
        ),
        (
            "\"region\": {\"auto\": {\"radius\": 0}}",
            "/textures/0/region/auto/radius",
        ),
        (
            "\"region\": {\"faces\": [0, -1]}",
            "/textures/0/region/faces/1",
        ),
        ("\"object\": -1", "/textures/0/object"),
        ("\"object\": \"\"", "/textures/0/object"),
    ] {
        let e = refuse(&with(extra));
        assert!(matches!(e, HintsError::OutOfRange { .. }), "{extra}: {e}");
        assert_eq!(location(&e).0, pointer, "{extra}");
        assert_eq!(location(&e).1, 12, "{extra}");
    }
}

#[test]
fn wrong_length() {
    let e = refuse(&BASE.replace("{\"at\": [1, 2, 3]}", ""));
    assert!(matches!(e, HintsError::Length { found: 0, .. }), "{e}");
    assert_eq!(location(&e), ("/textures/0/demonstration", 9, 24));
    let e = refuse("{\"version\": 1, \"textures\": []}");
    assert!(matches!(e, HintsError::Length { .. }), "{e}");
    assert_eq!(location(&e).0, "/textures");
    let e = refuse(&BASE.replace("[1, 2, 3]", "[1, 2, 3, 4]"));
    assert!(matches!(e, HintsError::Length { found: 4, .. }), "{e}");
    let e = refuse(&BASE.replace(
        "]\n    }\n  ]",
        "],\n      \"count\": [1, 2, 3]\n    }\n  ]",
    ));
    assert!(matches!(e, HintsError::Length { .. }), "{e}");
    let e = refuse(&BASE.replace(
        "]\n    }\n  ]",
        "],\n      \"stroke\": [[0, 0, 0]]\n    }\n  ]",
    ));
    assert!(matches!(e, HintsError::Length { .. }), "{e}");
    // A points shape is bounded, since its simplicity check is quadratic.
    let n = hints::MAX_RING_VERTICES + 1;
    let ring: Vec<String> = (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            format!("[{}, {}]", a.cos(), a.sin())
        })
        .collect();
    let text = BASE.replace(
        "{\"circle\": {\"diameter\": 2}}",
        &format!("{{\"points\": {{\"outer\": [{}]}}}}", ring.join(", ")),
    );
    let e = refuse(&text);
    assert!(matches!(e, HintsError::Length { .. }), "{e}");
    assert_eq!(location(&e).0, "/textures/0/element/shape/points/outer");
}

#[test]
fn unsupported_version() {
    for v in ["2", "0", "1.5"] {
        let e = refuse(&BASE.replace("\"version\": 1", &format!("\"version\": {v}")));
        assert!(
            matches!(&e, HintsError::Version { found, .. } if found == v),
            "{e}"
        );
        assert_eq!(location(&e), ("/version", 2, 14));
    }
}

#[test]
fn invalid_points_polygon() {
    let shape = |outer: &str, holes: &str| {
        BASE.replace(
            "{\"circle\": {\"diameter\": 2}}",
            &format!("{{\"points\": {{\"outer\": {outer}, \"holes\": {holes}}}}}"),
        )
    };
    let square = "[[0, 0], [4, 0], [4, 4], [0, 4]]";
    let bow_tie = "[[0, 0], [4, 4], [4, 0], [0, 4]]";
    let e = refuse(&shape(bow_tie, "[]"));
    assert!(matches!(e, HintsError::InvalidPolygon { .. }), "{e}");
    assert_eq!(location(&e).0, "/textures/0/element/shape/points/outer");
    let e = refuse(&shape(square, "[[[3, 3], [5, 3], [5, 5], [3, 5]]]"));
    assert!(matches!(e, HintsError::InvalidPolygon { .. }), "{e}");
    assert_eq!(location(&e).0, "/textures/0/element/shape/points/holes/0");
    let e = refuse(&shape(
        square,
        "[[[1, 1], [2, 1], [2, 2]], [[1.5, 1.2], [3, 1.2], [3, 3]]]",
    ));
    assert_eq!(location(&e).0, "/textures/0/element/shape/points/holes/1");
    let e = refuse(&shape("[[0, 0], [1, 1], [2, 2]]", "[]"));
    assert!(e.to_string().contains("no area"), "{e}");
}

#[test]
fn conflicting_options() {
    let with =
        |extra: &str| BASE.replace("]\n    }\n  ]", &format!("],\n      {extra}\n    }}\n  ]"));
    for (extra, key) in [
        ("\"pattern\": \"stroke\"", "pattern"),
        ("\"pattern\": \"line\"", "pattern"),
        ("\"pattern\": \"grid\"", "pattern"),
        ("\"pattern\": \"single\", \"count\": [3]", "count"),
        (
            "\"pattern\": \"auto\", \"stroke\": [[0,0,0],[1,0,0]], \"pattern\": \"stroke\"",
            "",
        ),
    ] {
        let e = refuse(&with(extra));
        if key.is_empty() {
            assert!(matches!(e, HintsError::DuplicateKey { .. }), "{e}");
            continue;
        }
        assert!(matches!(e, HintsError::Conflict { .. }), "{extra}: {e}");
        assert_eq!(location(&e).0, format!("/textures/0/{key}"));
    }
    let two = BASE.replace(
        "{\"at\": [1, 2, 3]}",
        "{\"at\": [1, 2, 3]}, {\"at\": [1, 3, 3]}",
    );
    let e = refuse(&two.replace(
        "]\n    }\n  ]",
        "],\n      \"pattern\": \"line\", \"count\": [3, 3]\n    }\n  ]",
    ));
    assert!(matches!(e, HintsError::Conflict { .. }), "{e}");
}

#[test]
fn model_units_on_a_3mf() {
    let text = BASE.replace(
        "\"version\": 1",
        "\"version\": 1,\n  \"model_units\": \"cm\"",
    );
    let h = hints::parse(&text, Path::new("part.tabby.json")).expect("valid alone");
    assert_eq!(
        h.model_unit(Format::Stl, Unit::Millimeter).ok(),
        Some(Unit::Centimeter)
    );
    let e = h
        .model_unit(Format::ThreeMf, Unit::Millimeter)
        .expect_err("refused");
    assert!(matches!(e, HintsError::ModelUnitsFor3mf { .. }), "{e}");
    assert_eq!(location(&e), ("/model_units", 3, 3));
}

#[test]
fn unreadable_file() {
    let e = hints::read_path(Path::new("no/such/part.tabby.json")).expect_err("refused");
    assert!(matches!(e, HintsError::Io { .. }), "{e}");
    assert!(e.location().is_none());
    assert!(e.to_string().contains("no/such/part.tabby.json"), "{e}");
}

#[test]
fn no_input_panics() {
    // Truncations and byte flips of a valid file: every one is an error value or a value.
    let text = BASE.as_bytes();
    for cut in 0..text.len() {
        let s = String::from_utf8_lossy(&text[..cut]);
        let _ = hints::parse(&s, Path::new("p"));
    }
    for i in 0..text.len() {
        for b in [b'"', b'{', b']', b'0', b'-', b'x', b','] {
            let mut t = text.to_vec();
            t[i] = b;
            let _ = hints::parse(&String::from_utf8_lossy(&t), Path::new("p"));
        }
    }
}
