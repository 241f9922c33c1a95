use super::*;
use crate::mesh::primitives::{cylinder, grid_box};
use crate::region::tests::{centre, welded};

/// A mesh welded, with its adjacency and BVH.
fn prepared(mesh: &Mesh) -> (Mesh, Adjacency, Bvh) {
    let (m, a) = welded(mesh);
    let b = Bvh::new(&m);
    (m, a, b)
}

/// The faces of a mask.
fn faces_of(mask: &[bool]) -> Vec<u32> {
    (0..mask.len() as u32)
        .filter(|&f| mask[f as usize])
        .collect()
}

/// The distance from `x` to triangle `f`, by the closest point (a route independent of the
/// segment–triangle distance).
fn point_face_distance(m: &Mesh, f: u32, x: Vec3) -> f64 {
    let [p, q, r] = m.corners(f as usize);
    (closest_point_on_triangle(x, p, q, r).0 - x).length()
}

#[test]
fn segment_triangle_distance_covers_ends_sides_and_crossings() {
    let (p, q, r) = (Vec3::ZERO, Vec3::X * 4.0, Vec3::Y * 4.0);
    // Above the inside: the lower end's height.
    let d = segment_triangle_distance(Vec3::new(1.0, 1.0, 2.0), Vec3::new(1.0, 1.0, 5.0), p, q, r);
    assert!((d - 2.0).abs() < 1e-12);
    // Through the inside: zero.
    let d = segment_triangle_distance(Vec3::new(1.0, 1.0, -1.0), Vec3::new(1.0, 1.0, 1.0), p, q, r);
    assert_eq!(d, 0.0);
    // Through the plane outside, passing a side: the distance to that side, not zero.
    let d = segment_triangle_distance(Vec3::new(3.0, 3.0, -1.0), Vec3::new(3.0, 3.0, 1.0), p, q, r);
    assert!((d - 2.0 / 2f64.sqrt()).abs() < 1e-12, "{d}");
    // Crossing under a side, parallel to the plane: the side–segment distance.
    let d = segment_triangle_distance(
        Vec3::new(2.0, -1.0, -3.0),
        Vec3::new(2.0, 1.0, -3.0),
        p,
        q,
        r,
    );
    assert!((d - 3.0).abs() < 1e-12, "{d}");
    // A point (a dab) beyond a corner.
    let x = Vec3::new(-3.0, -4.0, 0.0);
    assert!((segment_triangle_distance(x, x, p, q, r) - 5.0).abs() < 1e-12);
}

#[test]
fn segment_segment_distance_of_skew_parallel_and_degenerate_segments() {
    let d = segment_segment_distance(
        Vec3::new(-1.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, -1.0, 2.0),
        Vec3::new(0.0, 1.0, 2.0),
    );
    assert!((d - 2.0).abs() < 1e-12);
    let d = segment_segment_distance(
        Vec3::ZERO,
        Vec3::X,
        Vec3::new(3.0, 1.0, 0.0),
        Vec3::new(5.0, 1.0, 0.0),
    );
    assert!((d - 5f64.sqrt()).abs() < 1e-12, "{d}");
    let d = segment_segment_distance(
        Vec3::ZERO,
        Vec3::ZERO,
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
    );
    assert!((d - 2f64.sqrt()).abs() < 1e-12);
}

#[test]
fn a_dab_paints_exactly_the_faces_within_its_radius() {
    let (m, a, b) = prepared(&cylinder(10.0, 30.0, 64, 30));
    let x = Vec3::new(10.0, 0.0, 15.0);
    let brush = Brush {
        points: vec![x],
        radius: 4.0,
    };
    let painted = brushed(&m, &a, &b, &brush, 0.0).unwrap();
    let expected: Vec<u32> = (0..m.triangles.len() as u32)
        .filter(|&f| point_face_distance(&m, f, x) <= 4.0)
        .collect();
    assert!(!expected.is_empty());
    assert_eq!(faces_of(&painted), expected);
}

#[test]
fn a_stroke_paints_its_tube_and_nothing_beyond() {
    let (m, a, b) = prepared(&cylinder(10.0, 30.0, 64, 30));
    // Up the side at angle 0, then around a quarter turn at the top.
    let mut points: Vec<Vec3> = (0..=10)
        .map(|k| Vec3::new(10.0, 0.0, 3.0 + 2.0 * k as f64))
        .collect();
    points.extend((1..=8).map(|k| {
        let phi = std::f64::consts::FRAC_PI_2 * k as f64 / 8.0;
        Vec3::new(10.0 * phi.cos(), 10.0 * phi.sin(), 23.0)
    }));
    let radius = 1.5;
    let painted = faces_of(
        &brushed(
            &m,
            &a,
            &b,
            &Brush {
                points: points.clone(),
                radius,
            },
            0.0,
        )
        .unwrap(),
    );
    // Every painted face comes within the radius of some stroke point's neighbourhood (the
    // points are 2 mm or less apart, so within radius + 1.05 of a point)...
    for &f in &painted {
        let near = points
            .iter()
            .map(|&p| point_face_distance(&m, f, p))
            .fold(f64::INFINITY, f64::min);
        assert!(near <= radius + 1.05, "face {f} is {near} from every point");
    }
    // ... and every face within the radius of a stroke point is painted.
    for f in 0..m.triangles.len() as u32 {
        if points
            .iter()
            .any(|&p| point_face_distance(&m, f, p) <= radius)
        {
            assert!(painted.contains(&f), "face {f} near a point is not painted");
        }
    }
}

#[test]
fn a_brush_does_not_reach_through_a_thin_wall() {
    // A plate 20 × 20 × 0.5: a dab of radius 2 on the top is within 0.5 of the bottom in 3D.
    let (m, a, b) = prepared(&grid_box(20, Vec3::new(20.0, 20.0, 0.5)));
    let brush = Brush {
        points: vec![Vec3::new(10.0, 10.0, 0.5)],
        radius: 2.0,
    };
    let painted = faces_of(&brushed(&m, &a, &b, &brush, 0.0).unwrap());
    assert!(!painted.is_empty());
    for &f in &painted {
        assert!(
            m.face_cross(f as usize).normalize().z > 0.99,
            "face {f} is not on the top"
        );
    }
}

/// The side faces of a cylinder of radius 10 and height 30.
fn side(m: &Mesh) -> Vec<u32> {
    (0..m.triangles.len() as u32)
        .filter(|&f| m.face_cross(f as usize).normalize().z.abs() < 1e-9)
        .collect()
}

#[test]
fn exclude_takes_its_band_out_of_the_base() {
    let (m, a, b) = prepared(&cylinder(10.0, 30.0, 64, 30));
    let base = side(&m);
    // A band down the side at angle π: the annulus becomes a disc.
    let band = Brush {
        points: vec![Vec3::new(-10.0, 0.0, 1.0), Vec3::new(-10.0, 0.0, 29.0)],
        radius: 2.0,
    };
    let seed = base
        .iter()
        .copied()
        .find(|&f| centre(&m, f).x > 9.0)
        .unwrap();
    let painted = paint(
        &m,
        &a,
        &b,
        Paint {
            base: Some(&base),
            include: &[],
            exclude: std::slice::from_ref(&band),
            reach: 0.0,
        },
        seed,
    )
    .unwrap();
    assert!(painted.excluded > 0 && painted.included == 0);
    for &f in &painted.faces {
        assert!(base.contains(&f));
        let d = segment_triangle_distance(
            band.points[0],
            band.points[1],
            m.corners(f as usize)[0],
            m.corners(f as usize)[1],
            m.corners(f as usize)[2],
        );
        assert!(d > band.radius, "face {f} touches the excluded band ({d})");
    }
    // The rest of the side is kept: one piece, no face lost beyond those the band touches.
    let touching = (base.iter())
        .filter(|&&f| {
            let [p, q, r] = m.corners(f as usize);
            segment_triangle_distance(band.points[0], band.points[1], p, q, r) <= band.radius
        })
        .count();
    assert!(touching > 0 && painted.excluded >= touching);
    assert_eq!(painted.faces.len(), base.len() - touching);
}

#[test]
fn a_band_around_the_side_keeps_the_first_units_piece() {
    let (m, a, b) = prepared(&cylinder(10.0, 30.0, 64, 30));
    let ring: Vec<Vec3> = (0..=64)
        .map(|k| {
            let phi = std::f64::consts::TAU * k as f64 / 64.0;
            Vec3::new(10.0 * phi.cos(), 10.0 * phi.sin(), 15.0)
        })
        .collect();
    let include = Brush {
        points: vec![Vec3::new(10.0, 0.0, 1.0), Vec3::new(10.0, 0.0, 29.0)],
        radius: 40.0,
    };
    let exclude = Brush {
        points: ring,
        radius: 2.0,
    };
    let seed = side(&m)
        .into_iter()
        .find(|&f| centre(&m, f).x > 9.0 && centre(&m, f).z < 5.0)
        .unwrap();
    let painted = paint(
        &m,
        &a,
        &b,
        Paint {
            base: None,
            include: &[include],
            exclude: &[exclude],
            reach: 0.0,
        },
        seed,
    )
    .unwrap();
    assert!(!painted.faces.is_empty());
    for &f in &painted.faces {
        // The lower piece only: side faces below the band and the bottom cap.
        assert!(centre(&m, f).z < 13.0, "face {f} is not below the band");
    }
    assert!(
        painted
            .faces
            .iter()
            .any(|&f| m.face_cross(f as usize).z < 0.0),
        "the bottom cap is included"
    );
}

#[test]
fn stroke_points_off_the_surface_are_named() {
    let (m, a, b) = prepared(&cylinder(10.0, 30.0, 32, 10));
    let good = Brush {
        points: vec![Vec3::new(10.0, 0.0, 10.0)],
        radius: 1.0,
    };
    let bad = Brush {
        points: vec![Vec3::new(10.0, 0.0, 10.0), Vec3::new(25.0, 0.0, 10.0)],
        radius: 1.0,
    };
    let err = paint(
        &m,
        &a,
        &b,
        Paint {
            base: None,
            include: std::slice::from_ref(&good),
            exclude: &[good.clone(), bad],
            reach: 0.5,
        },
        0,
    )
    .unwrap_err();
    let PaintError::OffSurface {
        side,
        stroke,
        point,
        distance,
        limit,
    } = err.clone()
    else {
        panic!("{err:?}");
    };
    assert_eq!((side, stroke, point), (PaintSide::Exclude, 1, 1));
    assert!((distance - 15.0).abs() < 1e-9 && (limit - 1.5).abs() < 1e-12);
    assert!(
        err.to_string().contains("point 1 of exclude stroke 1"),
        "{err}"
    );
}

#[test]
fn a_first_unit_on_excluded_paint_is_an_error() {
    let (m, a, b) = prepared(&cylinder(10.0, 30.0, 32, 10));
    let at = Vec3::new(10.0, 0.0, 10.0);
    let seed = b.closest_point(&m, at).unwrap().face;
    let dab = Brush {
        points: vec![at],
        radius: 2.0,
    };
    let everything = crate::region::all(&m);
    let err = paint(
        &m,
        &a,
        &b,
        Paint {
            base: Some(&everything),
            include: &[],
            exclude: std::slice::from_ref(&dab),
            reach: 0.0,
        },
        seed,
    )
    .unwrap_err();
    assert!(
        matches!(err, PaintError::FirstUnitOutside { face, why: "excluded by a stroke" } if face == seed)
    );
    let err = paint(
        &m,
        &a,
        &b,
        Paint {
            base: None,
            include: &[],
            exclude: &[],
            reach: 0.0,
        },
        seed,
    )
    .unwrap_err();
    assert!(matches!(err, PaintError::FirstUnitOutside { .. }));
}
