use super::*;
use crate::param::{ChartOptions, chart};

/// A whole sphere of radius 20 (an icosphere: no poles) charted as one closed region, and
/// its surroundings.
struct Sphere {
    mesh: Mesh,
    adjacency: Adjacency,
    chart: Chart,
    index: ChartIndex,
    locator: ChartLocator,
}

impl Sphere {
    fn new() -> Sphere {
        let mesh = crate::mesh::primitives::icosphere(20.0, 4);
        let faces: Vec<u32> = (0..mesh.triangles.len() as u32).collect();
        let chart = chart(&mesh, &faces, &ChartOptions::DEFAULT).unwrap();
        Sphere {
            adjacency: Adjacency::new(&mesh),
            index: ChartIndex::new(&chart, mesh.triangles.len()),
            locator: ChartLocator::new(&chart),
            mesh,
            chart,
        }
    }

    fn around(&self) -> Surroundings<'_> {
        Surroundings {
            mesh: &self.mesh,
            adjacency: &self.adjacency,
            chart: &self.chart,
            index: &self.index,
            locator: &self.locator,
        }
    }

    /// The surface point of a chart point on or within rounding of the chart: the chart
    /// triangle it lies least outside of, its weights clamped.
    fn lift_nearest(&self, uv: DVec2) -> Vec3 {
        let (entry, w) = (self.chart.corner_uv.iter().enumerate())
            .filter_map(|(e, t)| weights(t, uv).map(|w| (e, w)))
            .min_by(|x, y| {
                let out = |w: &[f64; 3]| -w.iter().copied().fold(0.0, f64::min);
                out(&x.1).total_cmp(&out(&y.1))
            })
            .unwrap();
        let w = w.map(|x| x.max(0.0));
        let [a, b, c] = self.mesh.corners(self.chart.faces[entry] as usize);
        (a * w[0] + b * w[1] + c * w[2]) / (w[0] + w[1] + w[2])
    }

    /// The surface point of a chart point.
    fn lift(&self, uv: DVec2) -> Vec3 {
        let at = self.locator.locate(&self.chart, uv).unwrap();
        let [a, b, c] = self.mesh.corners(self.chart.faces[at.entry] as usize);
        let [w0, w1, w2] = at.weights;
        a * w0 + b * w1 + c * w2
    }
}

/// A square of side `side` around `center`, counter-clockwise.
fn square(center: DVec2, side: f64) -> PolygonWithHoles {
    let h = side / 2.0;
    PolygonWithHoles::new(
        [(-h, -h), (h, -h), (h, h), (-h, h)]
            .map(|(x, y)| center + DVec2::new(x, y))
            .to_vec(),
    )
}

/// The area of a ring lifted to the surface, as a fan from its lifted centre.
fn surface_area(points: &[Vec3], center: Vec3) -> f64 {
    (0..points.len())
        .map(|i| {
            let (a, b) = (points[i], points[(i + 1) % points.len()]);
            (a - center).cross(b - center).length() / 2.0
        })
        .sum()
}

#[test]
fn a_square_keeps_its_size_and_corners_where_the_chart_stretches() {
    let sphere = Sphere::new();
    let chart_area = |entry: usize| {
        let [a, b, c] = sphere.chart.corner_uv[entry];
        (b - a).perp_dot(c - a) / 2.0
    };
    let surface_area_of = |entry: usize| {
        let [a, b, c] = sphere.mesh.corners(sphere.chart.faces[entry] as usize);
        (b - a).cross(c - a).length() / 2.0
    };
    // The most shrunk and the most stretched faces of the chart whose surroundings
    // unfold (faces by a cut of the chart do not).
    let ratio = |e: usize| chart_area(e) / surface_area_of(e);
    let mut entries: Vec<usize> = (0..sphere.chart.faces.len()).collect();
    entries.sort_by(|&i, &j| ratio(i).total_cmp(&ratio(j)));
    let side = 3.0;
    let center_of = |e: usize| {
        let [a, b, c] = sphere.chart.corner_uv[e];
        (a + b + c) / 3.0
    };
    // Faces whose square unfolds and lies wholly inside the chart (not across its cut).
    let unfolds = |e: &usize| {
        (UnitMap::new(sphere.around(), center_of(*e), side)).is_some_and(|map| {
            !map.under_a_cut() && {
                let carried = map.carry(&square(center_of(*e), side))[0].outer.clone();
                (carried.iter()).all(|&q| sphere.locator.locate(&sphere.chart, q).is_some())
            }
        })
    };
    let lo = *entries.iter().find(|e| unfolds(e)).unwrap();
    let hi = *entries.iter().rev().find(|e| unfolds(e)).unwrap();
    assert!(
        ratio(hi) / ratio(lo) > 1.2,
        "the chart must stretch for the test to mean something: {} .. {}",
        ratio(lo),
        ratio(hi)
    );
    for entry in [lo, hi] {
        let center = center_of(entry);
        let map = UnitMap::new(sphere.around(), center, side).unwrap();
        let poly = square(center, side);
        let carried = map.carry(&poly)[0].outer.clone();
        let corners: Vec<DVec2> = (poly.outer.iter())
            .map(|&q| map.carry(&PolygonWithHoles::new(vec![q]))[0].outer[0])
            .collect();
        let lifted: Vec<Vec3> = carried.iter().map(|&q| sphere.lift(q)).collect();
        let area = surface_area(&lifted, sphere.lift(center));
        assert!(
            (area / (side * side) - 1.0).abs() < 0.02,
            "entry {entry} (chart scale {:.3}): area {area:.4} of {}",
            ratio(entry),
            side * side
        );
        for corner in corners {
            let k = (carried.iter())
                .position(|q| q.distance(corner) < 1e-9)
                .expect("every corner is kept");
            let n = carried.len();
            let p = lifted[k];
            let (before, after) = (lifted[(k + n - 1) % n] - p, lifted[(k + 1) % n] - p);
            let angle = before.angle_between(after).to_degrees();
            assert!(
                (angle - 90.0).abs() < 2.0,
                "entry {entry}: a corner of {angle:.2}°"
            );
        }
    }
}

/// The area of polygons in the chart lifted to the surface, projected on the plane normal to
/// `normal` at `center` (signed, so that a border traced there and back, along both sides of
/// a cut, cancels).
fn lifted_area(sphere: &Sphere, polys: &[PolygonWithHoles], center: Vec3, normal: Vec3) -> f64 {
    let ring_area = |ring: &[DVec2]| -> f64 {
        let points: Vec<Vec3> = ring.iter().map(|&q| sphere.lift_nearest(q)).collect();
        (0..points.len())
            .map(|i| {
                let (a, b) = (points[i], points[(i + 1) % points.len()]);
                (a - center).cross(b - center).dot(normal) / 2.0
            })
            .sum()
    };
    (polys.iter())
        .map(|p| ring_area(&p.outer) + p.holes.iter().map(|h| ring_area(h)).sum::<f64>())
        .sum()
}

#[test]
fn a_square_across_the_charts_cut_and_over_its_end_is_whole_on_both_sides() {
    let sphere = Sphere::new();
    let side = 3.0;
    let (mut across, mut over_the_end) = (0, 0);
    for entry in 0..sphere.chart.faces.len() {
        let [a, b, c] = sphere.chart.corner_uv[entry];
        let center = (a + b + c) / 3.0;
        let Some(map) = UnitMap::new(sphere.around(), center, side) else {
            continue;
        };
        if !map.under_a_cut() {
            continue;
        }
        let ends_under = map.cut_inside && map.sheets == 1;
        if ends_under {
            over_the_end += 1;
        } else {
            across += 1;
        }
        let carried = map.carry(&square(center, side));
        let point = sphere.lift(center);
        let area = lifted_area(&sphere, &carried, point, point.normalize());
        // The sphere's curvature over a square of side 3 on radius 20: well under 1%.
        assert!(
            (area / (side * side) - 1.0).abs() < 0.02,
            "entry {entry} ({} pieces, the cut ending under it: {ends_under}): area {area:.4} \
             of {}",
            carried.len(),
            side * side
        );
    }
    assert!(
        across > 0 && over_the_end > 0,
        "{across} across, {over_the_end} over the end"
    );
}

#[test]
fn a_flat_chart_carries_a_polygon_unchanged_but_split_at_sides() {
    let mesh = crate::mesh::primitives::grid_box(8, Vec3::new(20.0, 20.0, 2.0));
    let top: Vec<u32> = (0..mesh.triangles.len() as u32)
        .filter(|&f| mesh.face_cross(f as usize).normalize().z > 0.99)
        .collect();
    let chart = chart(&mesh, &top, &ChartOptions::DEFAULT).unwrap();
    let adjacency = Adjacency::new(&mesh);
    let index = ChartIndex::new(&chart, mesh.triangles.len());
    let locator = ChartLocator::new(&chart);
    let around = Surroundings {
        mesh: &mesh,
        adjacency: &adjacency,
        chart: &chart,
        index: &index,
        locator: &locator,
    };
    let [a, b, c] = chart.corner_uv[top.len() / 2];
    let center = (a + b + c) / 3.0;
    let map = UnitMap::new(around, center, 6.0).unwrap();
    let poly = square(center, 6.0);
    let carried = map.carry(&poly)[0].outer.clone();
    // Cells are 2.5 mm: each side of 6 mm crosses grid lines and diagonals.
    assert!(carried.len() > 8, "{}", carried.len());
    let area = crate::shape::ring::signed_area(&carried);
    // The chart of a flat face is rigid to ARAP's tolerance.
    assert!((area - 36.0).abs() < 1e-6, "{area}");
    for q in &carried {
        let d = *q - center;
        assert!(
            (d.x.abs() - 3.0).abs() < 1e-6 || (d.y.abs() - 3.0).abs() < 1e-6,
            "{d} is on the square's outline"
        );
    }
}
