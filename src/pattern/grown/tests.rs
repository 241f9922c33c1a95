use super::*;

#[test]
fn transport_keeps_the_angle_with_the_path() {
    let (d0, n0) = (Vec3::X, Vec3::Z);
    let v = Vec3::new(1.0, 1.0, 0.0);
    // Arriving on a plane tilted about x, running along y.
    let (d1, n1) = (Vec3::Y, Vec3::new(0.0, 0.0, 1.0));
    let w = transport(v, d0, n0, d1, n1);
    assert!((w.length() - v.length()).abs() < 1e-12);
    assert!((w.normalize().dot(d1) - v.normalize().dot(d0)).abs() < 1e-12);
    assert!(w.dot(n1).abs() < 1e-12);
    // Left of the path stays left.
    assert!(n1.dot(d1.cross(w)) > 0.0);
}

/// A whole icosphere of radius 20, charted as one closed region.
fn sphere() -> (Mesh, Chart) {
    let mesh = crate::mesh::primitives::icosphere(20.0, 4);
    let faces: Vec<u32> = (0..mesh.triangles.len() as u32).collect();
    let chart = crate::param::chart(&mesh, &faces, &crate::param::ChartOptions::DEFAULT)
        .expect("a sphere charts");
    (mesh, chart)
}

#[test]
fn a_closed_chart_grows_and_a_flat_one_does_not() {
    let (_, chart) = sphere();
    assert!(reason(&chart, false, 0.1).is_some_and(|r| r.contains("closed")));
    // With a count, the chart's lattice counts along its axes.
    assert!(reason(&chart, true, 0.1).is_none());
    let plate = crate::mesh::primitives::grid_box(4, Vec3::new(8.0, 8.0, 2.0));
    let top: Vec<u32> = (0..plate.triangles.len() as u32)
        .filter(|&f| plate.face_cross(f as usize).normalize().z > 0.99)
        .collect();
    let flat = crate::param::chart(&plate, &top, &crate::param::ChartOptions::DEFAULT)
        .expect("a plate charts");
    assert!(reason(&flat, false, 0.1).is_none());
}

#[test]
fn a_grid_grown_over_a_sphere_keeps_its_spacing() {
    let (mesh, chart) = sphere();
    let surface = Surface {
        mesh: &mesh,
        adjacency: Adjacency::new(&mesh),
        chart: &chart,
        index: ChartIndex::new(&chart, mesh.triangles.len()),
    };
    // Three demonstrated units 3 mm apart at the face nearest the middle of the chart, far
    // from its cuts.
    let centroid = |t: &[DVec2; 3]| (t[0] + t[1] + t[2]) / 3.0;
    let middle = (chart.corner_uv.iter()).map(centroid).sum::<DVec2>() / chart.faces.len() as f64;
    let entry = (0..chart.faces.len())
        .min_by(|&i, &j| {
            let d = |k: usize| centroid(&chart.corner_uv[k]).distance(middle);
            d(i).total_cmp(&d(j))
        })
        .expect("faces");
    let face = chart.faces[entry];
    let [p, q, r] = mesh.corners(face as usize);
    let point = (p + q + r) / 3.0;
    let n = surface.normal(face);
    let a = (q - p).normalize() * 3.0;
    let b = n.cross(a);
    let uv = |v: Vec3| surface.uv(face, point, v).expect("on the chart");
    let demo = [Vec3::ZERO, a, b].map(|v| {
        let (o, d) = uv(v);
        crate::pattern::Demonstrated {
            uv: o + d,
            rotation: 0.0,
            scale: 1.0,
        }
    });
    let shape = [crate::shape::PolygonWithHoles::new(vec![
        DVec2::new(-1.0, -1.0),
        DVec2::new(1.0, -1.0),
        DVec2::new(1.0, 1.0),
        DVec2::new(-1.0, 1.0),
    ])];
    let layout = crate::pattern::infer(&crate::pattern::PatternInput {
        pattern: crate::vocab::Pattern::Grid,
        count: None,
        edge: crate::vocab::Edge::Whole,
        demonstrated: &demo,
        stroke: None,
        first_axis: DVec2::X,
        shape: &shape,
        mesh: &mesh,
        chart: &chart,
        seed: 1,
        options: crate::pattern::PatternOptions::DEFAULT,
    })
    .expect("a grid");
    assert_eq!(layout.report.demonstrated, 3);
    assert!(
        (layout.report.notes.iter()).any(|n| n.contains("grown on the surface")),
        "{:?}",
        layout.report.notes
    );
    // Every centre lifted back to the surface: none nearer than REJECT steps to another (the
    // demonstrated chords, lifted from the face's plane onto its neighbours, are within 0.2% of 3)
    // (all face outwards on a sphere), each within a step of some other.
    let centres: Vec<Vec3> = (layout.placements.iter())
        .map(|p| surface.lift(p.center).expect("on the chart").1)
        .collect();
    // 4π·20² / 3² ≈ 559 cells.
    assert!(centres.len() > 450, "{}", centres.len());
    for (i, c) in centres.iter().enumerate() {
        let nearest = (centres.iter().enumerate())
            .filter(|&(j, _)| j != i)
            .map(|(_, d)| c.distance(*d))
            .fold(f64::INFINITY, f64::min);
        assert!(
            (REJECT * 3.0 * (1.0 - 2e-3)..=3.0 * 1.1).contains(&nearest),
            "centre {i}: {nearest}"
        );
    }
}

#[test]
fn barycentric_weights_extend_affinely() {
    let t = [Vec3::ZERO, Vec3::X, Vec3::Y];
    let w = barycentric(t, Vec3::new(0.25, 0.5, 3.0));
    assert_eq!(w, [0.25, 0.25, 0.5]);
    let w = barycentric(t, Vec3::new(2.0, 0.0, 0.0));
    assert_eq!(w, [-1.0, 2.0, 0.0]);
}
