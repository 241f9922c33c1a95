//! Primitive unit shapes: areas against their formulas, sizes as the format defines them,
//! orientation and validity.

use glam::DVec2;
use proptest::prelude::*;
use std::f64::consts::PI;
use std::path::Path;
use tabby::hints::Shape;
use tabby::shape::{self, PolygonWithHoles, ShapeError, ring};

fn polygons(s: &Shape, tolerance: f64) -> Vec<PolygonWithHoles> {
    shape::polygons(s, Path::new("."), tolerance).unwrap_or_else(|e| panic!("{e}"))
}

/// Outer rings counter-clockwise and simple, holes clockwise, simple and inside.
fn assert_valid(polys: &[PolygonWithHoles]) {
    for p in polys {
        assert!(
            ring::signed_area(&p.outer) > 0.0,
            "outer is counter-clockwise"
        );
        ring::check_simple(&p.outer).expect("outer is simple");
        for h in &p.holes {
            assert!(ring::signed_area(h) < 0.0, "hole is clockwise");
            ring::check_simple(h).expect("hole is simple");
            assert!(ring::ring_inside(h, &p.outer), "hole inside outer");
        }
    }
}

proptest! {
    #[test]
    fn regular_polygon_area(sides in 3u32..200, diameter in 0.01f64..1000.0) {
        let polys = polygons(&Shape::Polygon { sides, diameter }, 0.01);
        assert_valid(&polys);
        let r = diameter / 2.0;
        let n = f64::from(sides);
        let want = 0.5 * n * r * r * (2.0 * PI / n).sin();
        prop_assert!((shape::area(&polys) - want).abs() <= 1e-9 * want);
        // Circumscribed: a vertex on +X at distance r, all vertices at distance r.
        prop_assert_eq!(polys[0].outer[0], DVec2::new(r, 0.0));
        for v in &polys[0].outer {
            prop_assert!((v.length() - r).abs() <= 1e-12 * r);
        }
    }

    #[test]
    fn circle_area_within_tolerance(diameter in 0.05f64..500.0, tolerance in 0.001f64..0.1) {
        let polys = polygons(&Shape::Circle { diameter }, tolerance);
        assert_valid(&polys);
        let r = diameter / 2.0;
        let exact = PI * r * r;
        let area = shape::area(&polys);
        // Vertices just outside the circle, sides' midpoints just inside, each within the
        // tolerance: the area is within the ring of width `tolerance` on either side.
        prop_assert!((exact - area).abs() <= 2.0 * PI * r * tolerance, "{} vs {}", area, exact);
        let first = polys[0].outer[0];
        prop_assert!(first.y == 0.0 && first.x >= r && first.x - r <= tolerance * (1.0 + 1e-9));
        let o = &polys[0].outer;
        for i in 0..o.len() {
            let mid = (o[i] + o[(i + 1) % o.len()]) / 2.0;
            prop_assert!(r - mid.length() <= tolerance * (1.0 + 1e-9));
            prop_assert!(o[i].length() - r <= tolerance * (1.0 + 1e-9));
        }
    }

    #[test]
    fn star_area(points in 3u32..60, outer in 0.1f64..100.0, ratio in 0.05f64..0.95) {
        let inner = outer * ratio;
        let polys = polygons(&Shape::Star { points, outer, inner }, 0.01);
        assert_valid(&polys);
        // 2n triangles, each between an outer and an inner vertex, π/n apart.
        let n = f64::from(points);
        let want = n * (outer / 2.0) * (inner / 2.0) * (PI / n).sin();
        prop_assert!((shape::area(&polys) - want).abs() <= 1e-9 * want);
        prop_assert_eq!(polys[0].outer[0], DVec2::new(outer / 2.0, 0.0));
    }

    #[test]
    fn rounded_rect_area(w in 0.1f64..100.0, h in 0.1f64..100.0, k in 0.0f64..=1.0) {
        let r = k * w.min(h) / 2.0;
        let tolerance = 0.01;
        let polys = polygons(&Shape::Rect { width: w, height: h, corner_radius: r }, tolerance);
        assert_valid(&polys);
        let exact = w * h - (4.0 - PI) * r * r;
        let area = shape::area(&polys);
        prop_assert!(area <= exact * (1.0 + 1e-12));
        prop_assert!(exact - area <= 2.0 * PI * r * tolerance + 1e-9 * exact);
        let (lo, hi) = shape::bounds(&polys).expect("vertices");
        prop_assert!((hi - lo - DVec2::new(w, h)).abs().max_element() <= 1e-9 * w.max(h));
        prop_assert!((lo + hi).abs().max_element() <= 1e-9 * w.max(h), "centred");
    }
}

#[test]
fn points_are_reoriented_and_keep_their_holes() {
    let cw_outer = vec![
        DVec2::new(-2.0, -2.0),
        DVec2::new(-2.0, 2.0),
        DVec2::new(2.0, 2.0),
        DVec2::new(2.0, -2.0),
    ];
    let ccw_hole = vec![
        DVec2::new(-1.0, -1.0),
        DVec2::new(1.0, -1.0),
        DVec2::new(1.0, 1.0),
        DVec2::new(-1.0, 1.0),
    ];
    let polys = polygons(
        &Shape::Points {
            outer: cw_outer,
            holes: vec![ccw_hole],
        },
        0.01,
    );
    assert_valid(&polys);
    assert_eq!(shape::area(&polys), 16.0 - 4.0);
}

#[test]
fn shapes_built_in_code_are_checked() {
    let dot = Path::new(".");
    let bad = [
        Shape::Circle { diameter: 0.0 },
        Shape::Circle { diameter: f64::NAN },
        Shape::Rect {
            width: 1.0,
            height: 1.0,
            corner_radius: 0.6,
        },
        Shape::Polygon {
            sides: 2,
            diameter: 1.0,
        },
        Shape::Star {
            points: 5,
            outer: 1.0,
            inner: 1.0,
        },
    ];
    for s in &bad {
        assert!(
            matches!(shape::polygons(s, dot, 0.01), Err(ShapeError::Size { .. })),
            "{s:?}"
        );
    }
    let bow_tie = Shape::Points {
        outer: vec![DVec2::ZERO, DVec2::ONE, DVec2::X, DVec2::Y],
        holes: vec![],
    };
    assert!(matches!(
        shape::polygons(&bow_tie, dot, 0.01),
        Err(ShapeError::Ring { ring: 0, .. })
    ));
    let outside = Shape::Points {
        outer: vec![DVec2::ZERO, DVec2::X, DVec2::ONE, DVec2::Y],
        holes: vec![vec![
            DVec2::splat(2.0),
            DVec2::new(3.0, 2.0),
            DVec2::splat(3.0),
        ]],
    };
    assert!(matches!(
        shape::polygons(&outside, dot, 0.01),
        Err(ShapeError::HoleOutside { hole: 0 })
    ));
    for t in [0.0, -1.0, f64::INFINITY] {
        assert!(matches!(
            shape::polygons(&Shape::Circle { diameter: 1.0 }, dot, t),
            Err(ShapeError::Tolerance(_))
        ));
    }
}

#[test]
fn huge_circle_is_bounded() {
    let polys = polygons(&Shape::Circle { diameter: 1e9 }, 1e-6);
    assert_eq!(polys[0].outer.len(), shape::MAX_ARC_SEGMENTS);
}
