//! SVG units: every drawing of the paper's demo loads as valid polygons of the asked width,
//! fill rules and transforms are honoured, and bad files are typed errors naming the file.

use crate::common;

use glam::DVec2;
use std::f64::consts::PI;
use std::path::Path;
use tabby::hints::Shape;
use tabby::shape::{self, PolygonWithHoles, ShapeError, ring, svg};

const TOLERANCE: f64 = 0.01;

fn assert_valid(polys: &[PolygonWithHoles], name: &str) {
    assert!(!polys.is_empty(), "{name}: no polygon");
    for p in polys {
        assert!(
            ring::signed_area(&p.outer) > 0.0,
            "{name}: outer is counter-clockwise"
        );
        ring::check_simple(&p.outer).unwrap_or_else(|e| panic!("{name}: outer: {e}"));
        for h in &p.holes {
            assert!(ring::signed_area(h) < 0.0, "{name}: hole is clockwise");
            ring::check_simple(h).unwrap_or_else(|e| panic!("{name}: hole: {e}"));
            assert!(
                ring::ring_inside(h, &p.outer),
                "{name}: hole inside its outer"
            );
        }
    }
    // Distinct polygons do not overlap: no two outers share a point unless one lies in a
    // hole of the other.
    for (i, a) in polys.iter().enumerate() {
        for b in &polys[..i] {
            assert!(
                !ring::edges_meet(&a.outer, &b.outer),
                "{name}: outers cross"
            );
        }
    }
}

#[test]
fn every_paper_svg() {
    let dir = common::paper("svg");
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .expect("paper svg folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .collect();
    names.sort();
    assert!(names.len() >= 13, "{} files", names.len());
    for path in &names {
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("?");
        let width = 5.0;
        let file = path.file_name().expect("a name").into();
        let polys = shape::polygons(&Shape::Svg { file, width }, &dir, TOLERANCE)
            .unwrap_or_else(|e| panic!("{e}"));
        assert_valid(&polys, name);
        let (lo, hi) = shape::bounds(&polys).expect("vertices");
        assert!(
            (hi.x - lo.x - width).abs() < 1e-9,
            "{name}: width {}",
            hi.x - lo.x
        );
        assert!(((lo + hi) / 2.0).length() < 1e-9, "{name}: centred");
        let area = shape::area(&polys);
        assert!(
            area > 0.0 && area <= width * (hi.y - lo.y),
            "{name}: area {area}"
        );
        eprintln!(
            "{name}: {} polygons, {} holes, {} vertices, {:.3} x {:.3}, area {area:.4}",
            polys.len(),
            polys.iter().map(|p| p.holes.len()).sum::<usize>(),
            polys.iter().map(|p| p.vertices().count()).sum::<usize>(),
            hi.x - lo.x,
            hi.y - lo.y
        );
    }
}

#[test]
fn circle_svg_matches_the_disc() {
    // circle.svg: one circle, r = 210 in a 500 canvas; placed 4.2 wide it is a disc of r 2.1.
    let polys = svg::polygons(&common::paper("svg/circle.svg"), 4.2, TOLERANCE).expect("reads");
    assert_eq!(polys.len(), 1);
    let area = shape::area(&polys);
    let exact = PI * 2.1 * 2.1;
    assert!(
        (area - exact).abs() < 2.0 * PI * 2.1 * TOLERANCE,
        "{area} vs {exact}"
    );
    for v in polys[0].vertices() {
        assert!((v.length() - 2.1).abs() < TOLERANCE, "{v}");
    }
}

#[test]
fn hexagon_keeps_its_aspect_ratio() {
    // hexagon.svg: corners at x 93.231..275.769, y 87.459..245.541.
    let polys = svg::polygons(&common::paper("svg/hexagon.svg"), 10.0, TOLERANCE).expect("reads");
    let (lo, hi) = shape::bounds(&polys).expect("vertices");
    let want = 10.0 * (245.541 - 87.459) / (275.769 - 93.231);
    assert!(
        (hi.y - lo.y - want).abs() < 1e-3,
        "{} vs {want}",
        hi.y - lo.y
    );
    // A regular hexagon of circumradius 5 has area (3√3/2)·25.
    let area = shape::area(&polys);
    assert!((area - 1.5 * 3f64.sqrt() * 25.0).abs() < 0.01, "{area}");
}

fn from_text(text: &str) -> Result<Vec<PolygonWithHoles>, ShapeError> {
    svg::from_data(text.as_bytes(), Path::new("test.svg"), 10.0, TOLERANCE)
}

const RING: &str = "M 0 0 L 100 0 L 100 100 L 0 100 Z M 25 25 L 75 25 L 75 75 L 25 75 Z";

#[test]
fn fill_rules_make_holes_or_not() {
    // Both squares wound the same way: even-odd makes a hole, non-zero fills it.
    let doc = |rule: &str| {
        format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100"><path fill-rule="{rule}" d="{RING}"/></svg>"#
        )
    };
    let evenodd = from_text(&doc("evenodd")).expect("reads");
    assert_valid(&evenodd, "evenodd");
    assert_eq!(evenodd[0].holes.len(), 1);
    assert!(
        (shape::area(&evenodd) - 75.0).abs() < 1e-6,
        "{}",
        shape::area(&evenodd)
    );
    let nonzero = from_text(&doc("nonzero")).expect("reads");
    assert_eq!(nonzero[0].holes.len(), 0);
    assert!((shape::area(&nonzero) - 100.0).abs() < 1e-6);
    // Non-zero with the inner square wound the other way is a hole again.
    let reversed = "M 0 0 L 100 0 L 100 100 L 0 100 Z M 25 25 L 25 75 L 75 75 L 75 25 Z";
    let text = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100"><path d="{reversed}"/></svg>"#
    );
    let polys = from_text(&text).expect("reads");
    assert_eq!(polys[0].holes.len(), 1);
}

#[test]
fn shapes_transforms_and_union() {
    // A rect and a rotated rect that overlap, plus a circle far off: two polygons.
    let text = r#"<svg xmlns="http://www.w3.org/2000/svg" width="300" height="100">
      <g transform="translate(10 10)">
        <rect x="0" y="0" width="40" height="40"/>
        <rect x="20" y="20" width="40" height="40" transform="rotate(45 40 40)"/>
      </g>
      <circle cx="250" cy="50" r="20"/>
      <polygon points="100,0 120,0 110,20" fill="none" stroke="black"/>
    </svg>"#;
    let polys = from_text(text).expect("reads");
    assert_valid(&polys, "mixed");
    assert_eq!(
        polys.len(),
        2,
        "the overlapping rects merge, the stroked polygon is ignored"
    );
    // The SVG's y axis points down; ours up: the circle (right) stays right.
    let right = polys
        .iter()
        .max_by(|a, b| a.outer[0].x.total_cmp(&b.outer[0].x))
        .expect("two");
    assert!(right.vertices().all(|v| v.x > 0.0));
}

#[test]
fn flip_keeps_up_up() {
    // A triangle pointing up in the drawing (apex at small y) points up in the unit.
    let text = r#"<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100"><path d="M 50 0 L 100 100 L 0 100 Z"/></svg>"#;
    let polys = from_text(text).expect("reads");
    let apex = polys[0]
        .vertices()
        .max_by(|a, b| a.y.total_cmp(&b.y))
        .expect("vertices");
    assert!(apex.x.abs() < 1e-6 && apex.y > 0.0, "{apex}");
}

#[test]
fn curves_are_flattened_within_tolerance() {
    // A circle drawn with four cubic arcs (as usvg does) of radius 50, placed 10 wide.
    let text = r#"<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100"><circle cx="50" cy="50" r="50"/></svg>"#;
    let polys = from_text(text).expect("reads");
    let r = 5.0;
    for v in polys[0].vertices() {
        // The cubic approximation of a circle itself deviates by 2.7e-4 r.
        assert!(
            (v.length() - r).abs() < TOLERANCE + 3e-4 * r,
            "{}",
            v.length()
        );
    }
    let o = &polys[0].outer;
    for i in 0..o.len() {
        let mid = (o[i] + o[(i + 1) % o.len()]) / 2.0;
        assert!(r - mid.length() < TOLERANCE + 3e-4 * r);
    }
    let finer = svg::from_data(text.as_bytes(), Path::new("t.svg"), 10.0, 0.0001).expect("reads");
    assert!(finer[0].outer.len() > o.len());
}

#[test]
fn no_filled_area_is_an_error() {
    for body in [
        r#"<path d="M 0 0 L 10 10" stroke="black" fill="none"/>"#,
        r#"<rect width="10" height="10" fill-opacity="0"/>"#,
        r#"<path d="M 0 0 L 10 0 L 20 0 Z"/>"#,
        "",
    ] {
        let text = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="10" height="10">{body}</svg>"#
        );
        let e = from_text(&text).expect_err(body);
        assert!(
            matches!(&e, ShapeError::SvgEmpty { path } if path == Path::new("test.svg")),
            "{e}"
        );
        assert!(e.to_string().contains("test.svg"), "{e}");
    }
}

#[test]
fn unreadable_svg_is_an_error() {
    let e = from_text("<svg><path d=").expect_err("refused");
    assert!(matches!(e, ShapeError::SvgParse { .. }), "{e}");
    assert!(e.to_string().contains("test.svg"));
    let e = from_text("not xml at all").expect_err("refused");
    assert!(matches!(e, ShapeError::SvgParse { .. }), "{e}");
    let missing = Shape::Svg {
        file: "no-such.svg".into(),
        width: 1.0,
    };
    let e = shape::polygons(&missing, &common::paper("svg"), TOLERANCE).expect_err("refused");
    assert!(
        matches!(&e, ShapeError::SvgIo { path, .. } if path.ends_with("no-such.svg")),
        "{e}"
    );
}

#[test]
fn width_is_honoured_at_any_size() {
    for width in [0.5, 3.0, 80.0] {
        let polys =
            svg::polygons(&common::paper("svg/star-2.svg"), width, TOLERANCE).expect("reads");
        let (lo, hi) = shape::bounds(&polys).expect("vertices");
        assert!((hi.x - lo.x - width).abs() < 1e-9 * width);
        let _: DVec2 = hi - lo;
    }
}

#[test]
fn mutated_svgs_never_panic() {
    // Byte flips and truncations of real drawings: each is polygons or a typed error.
    for name in ["heart.svg", "star-2.svg", "fish.svg"] {
        let data = std::fs::read(common::paper(&format!("svg/{name}"))).expect("reads");
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        for round in 0..300 {
            let mut d = data.clone();
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let at = (state >> 33) as usize % d.len();
            if round % 3 == 0 {
                d.truncate(at);
            } else {
                d[at] = b"0-.e9,Z<\"M"[(state >> 20) as usize % 10];
            }
            if let Ok(polys) = svg::from_data(&d, Path::new(name), 5.0, TOLERANCE) {
                assert!(shape::area(&polys) > 0.0, "{name} round {round}");
            }
        }
    }
}
