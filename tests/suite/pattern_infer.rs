//! Pattern inference on real charts: the side of a cylinder (a seamless annulus), a flat plate
//! and the side of a cone frustum (a tapered annulus).

use glam::DVec2;
use tabby::hints::{Count, Edge, Pattern};
use tabby::mesh::{Mesh, Vec3, primitives};
use tabby::param::{Chart, ChartOptions, chart};
use tabby::pattern::{self, Demonstrated, Layout, PatternInput, PatternOptions};
use tabby::shape::{PolygonWithHoles, ring};
use tabby::texture::{ImprintOptions, UvRegion, imprint};

/// A charted region and the mesh it belongs to.
struct Charted {
    mesh: Mesh,
    chart: Chart,
}

/// The side of `primitives::cylinder(15, 40, 96, 24)`.
fn cylinder() -> Charted {
    let mesh = primitives::cylinder(15.0, 40.0, 96, 24);
    let region: Vec<u32> = (0..mesh.triangles.len() as u32)
        .filter(|&f| mesh.face_cross(f as usize).normalize().z.abs() < 1e-9)
        .collect();
    let chart = chart(&mesh, &region, &ChartOptions::DEFAULT).expect("cylinder side charts");
    Charted { mesh, chart }
}

/// A flat 60 × 40 plate of 30 × 20 squares in the z = 0 plane.
fn plate() -> Charted {
    let mesh = crate::common::flat_grid(30, 20, 2.0);
    let all: Vec<u32> = (0..mesh.triangles.len() as u32).collect();
    let exact = ChartOptions {
        max_iterations: 500,
        tolerance: 1e-12,
        ..ChartOptions::DEFAULT
    };
    let chart = chart(&mesh, &all, &exact).expect("plate charts");
    Charted { mesh, chart }
}

/// A cone frustum's side: radius 20 at z = 0, 12 at z = 30.
fn frustum() -> Charted {
    let c = primitives::cylinder(1.0, 30.0, 96, 16);
    let mesh = c.transformed(
        |p| {
            let r = 20.0 - 8.0 * p.z / 30.0;
            Vec3::new(p.x * r, p.y * r, p.z)
        },
        false,
    );
    let region: Vec<u32> = (0..mesh.triangles.len() as u32)
        .filter(|&f| mesh.face_cross(f as usize).normalize().z.abs() < 0.9)
        .collect();
    // ARAP needs more than the default steps to unroll the cone to its exact sector.
    let exact = ChartOptions {
        max_iterations: 2000,
        tolerance: 1e-13,
        ..ChartOptions::DEFAULT
    };
    let chart = chart(&mesh, &region, &exact).expect("frustum side charts");
    Charted { mesh, chart }
}

/// The closest point to `p` on triangle `t`, as barycentric weights.
fn closest_barycentric(p: Vec3, t: [Vec3; 3]) -> (f64, [f64; 3]) {
    let (a, b, c) = (t[0], t[1], t[2]);
    let n = (b - a).cross(c - a);
    let q = p - n * (p - a).dot(n) / n.length_squared();
    let area = |x: Vec3, y: Vec3, z: Vec3| (y - x).cross(z - x).dot(n) / n.length_squared();
    let w = [area(q, b, c), area(a, q, c), area(a, b, q)];
    if w.iter().all(|&x| x >= 0.0) {
        return (p.distance(q), w);
    }
    let mut best = (f64::INFINITY, [0.0; 3]);
    for k in 0..3 {
        let (u, v) = (t[k], t[(k + 1) % 3]);
        let s = ((p - u).dot(v - u) / (v - u).length_squared()).clamp(0.0, 1.0);
        let d = p.distance(u + s * (v - u));
        if d < best.0 {
            let mut w = [0.0; 3];
            w[k] = 1.0 - s;
            w[(k + 1) % 3] = s;
            best = (d, w);
        }
    }
    best
}

impl Charted {
    /// The UV of the region's point nearest `p` (brute force over the region).
    fn uv(&self, p: Vec3) -> DVec2 {
        let mut best = (f64::INFINITY, DVec2::ZERO);
        for (f, q) in self.chart.faces.iter().zip(&self.chart.corner_uv) {
            let (d, w) = closest_barycentric(p, self.mesh.corners(*f as usize));
            if d < best.0 {
                best = (d, w[0] * q[0] + w[1] * q[1] + w[2] * q[2]);
            }
        }
        best.1
    }

    fn demo(&self, points: &[(Vec3, f64, f64)]) -> Vec<Demonstrated> {
        points
            .iter()
            .map(|&(p, rotation, scale)| Demonstrated {
                uv: self.uv(p),
                rotation,
                scale,
            })
            .collect()
    }

    fn input<'a>(
        &'a self,
        pattern: Pattern,
        demonstrated: &'a [Demonstrated],
        shape: &'a [PolygonWithHoles],
    ) -> PatternInput<'a> {
        PatternInput {
            pattern,
            count: None,
            edge: Edge::Whole,
            demonstrated,
            stroke: None,
            first_axis: DVec2::X,
            shape,
            mesh: &self.mesh,
            chart: &self.chart,
            seed: 1,
            options: PatternOptions::DEFAULT,
        }
    }

    /// The v range of the chart's UV triangles.
    fn v_range(&self) -> (f64, f64) {
        self.chart
            .corner_uv
            .iter()
            .flatten()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.y), b.max(p.y))
            })
    }
}

/// The copy of `d` modulo `t` nearest zero.
fn shortest(d: DVec2, t: DVec2) -> DVec2 {
    [-1.0, 0.0, 1.0]
        .map(|k| d + k * t)
        .into_iter()
        .min_by(|p, q| p.length().total_cmp(&q.length()))
        .unwrap_or(d)
}

fn disc(diameter: f64) -> Vec<PolygonWithHoles> {
    let shape = tabby::hints::Shape::Circle { diameter };
    tabby::shape::polygons(
        &shape,
        std::path::Path::new("."),
        tabby::shape::DEFAULT_TOLERANCE,
    )
    .expect("a circle")
}

/// A point on the cylinder of radius 15 at `angle` (radians) and height `z`.
fn on_cylinder(angle: f64, z: f64) -> Vec3 {
    Vec3::new(15.0 * angle.cos(), 15.0 * angle.sin(), z)
}

/// The rings of every placement, shifted by `-k·T` for k in -1..=1 on a periodic chart.
fn rings(layout: &Layout, shape: &[PolygonWithHoles]) -> Vec<Vec<Vec<DVec2>>> {
    layout
        .placements
        .iter()
        .map(|p| pattern::footprint(shape, p.center, p.rotation, p.scale))
        .collect()
}

/// Asserts that no two placements' footprints share a point (modulo the period).
fn assert_no_overlap(layout: &Layout, shape: &[PolygonWithHoles], period: Option<DVec2>) {
    let all = rings(layout, shape);
    let shifts: Vec<DVec2> = match period {
        Some(t) => vec![-t, DVec2::ZERO, t],
        None => vec![DVec2::ZERO],
    };
    for i in 0..all.len() {
        for j in i + 1..all.len() {
            for s in &shifts {
                let moved: Vec<DVec2> = all[j][0].iter().map(|&p| p + *s).collect();
                assert!(
                    !ring::rings_touch(&all[i][0], &moved),
                    "units {i} and {j} overlap: {:?} {:?}",
                    layout.placements[i],
                    layout.placements[j]
                );
            }
        }
    }
}

#[test]
fn two_units_on_a_cylinder_give_one_seamless_ring() {
    let c = cylinder();
    let t = c.chart.period.expect("periodic");
    let spacing = 6.0;
    // The first unit sits on the seam, so that it crosses the chart's edge.
    let v = c.chart.seam_edges[0][0] as usize;
    let phi = c.mesh.positions[v].y.atan2(c.mesh.positions[v].x);
    let demo = c.demo(&[
        (on_cylinder(phi, 20.0), 0.0, 1.0),
        (on_cylinder(phi + spacing / 15.0, 20.0), 0.0, 1.0),
    ]);
    let shape = disc(3.0);
    let layout = pattern::infer(&c.input(Pattern::Auto, &demo, &shape)).expect("infers");
    let r = &layout.report;
    assert_eq!(r.pattern, Pattern::Line);
    let a = shortest(demo[1].uv - demo[0].uv, t);
    let s = a.length();
    let n = (t.length() / s).round() as usize;
    assert_eq!(layout.placements.len(), n, "{r:#?}");
    assert_eq!(r.units_around, Some(n as i64));
    let snap = r.snap.as_ref().expect("the spacing is snapped");
    let to = DVec2::from(snap.to[0]);
    assert!(
        (to.length() - t.length() / n as f64).abs() < 1e-9,
        "{snap:?}"
    );
    assert!((DVec2::from(snap.from[0]) - a).length() < 1e-9);
    assert_eq!(layout.placements[0].demonstrated, Some(0));
    assert_eq!(layout.placements[1].demonstrated, Some(1));
    assert_eq!(layout.placements[0].center, demo[0].uv);
    // Sorted around, consecutive units are one snapped step apart, and so are the last and
    // the first across the seam.
    let mut u: Vec<f64> = layout.placements.iter().map(|p| p.center.x).collect();
    u.sort_by(f64::total_cmp);
    let step = t.length() / n as f64;
    for w in u.windows(2) {
        assert!((w[1] - w[0] - step).abs() < 1e-9, "{w:?}");
    }
    assert!((u[0] + t.length() - u[n - 1] - step).abs() < 1e-9);
    assert!(
        layout
            .placements
            .iter()
            .all(|p| (p.center.y - demo[0].uv.y).abs() < 1e-9)
    );
    assert_no_overlap(&layout, &shape, Some(t));

    // The placed polygons: units that cross the chart's edge get a copy one period away, and
    // the imprint accepts them all.
    let placed = pattern::placed(&layout, &shape, &c.chart);
    assert!(placed.len() > n, "{} polygons for {n} units", placed.len());
    assert!(placed.iter().all(|p| (p.unit as usize) < n));
    let region = UvRegion {
        faces: &c.chart.faces,
        corner_uv: &c.chart.corner_uv,
    };
    let imp = imprint(&c.mesh, &region, &placed, &ImprintOptions::DEFAULT).expect("imprints");
    // Every unit's inside area equals the disc's: the seam copies join without a gap.
    let inside: f64 = (0..imp.mesh.triangles.len())
        .filter(|&f| imp.inside[f])
        .map(|f| imp.mesh.face_cross(f).length() / 2.0)
        .sum();
    let expected = n as f64 * tabby::shape::area(&shape);
    assert!(
        (inside - expected).abs() < 0.01 * expected,
        "{inside} vs {expected}"
    );
}

#[test]
fn a_snap_that_would_make_units_overlap_takes_the_next_count() {
    let c = cylinder();
    let t = c.chart.period.expect("periodic");
    // 15.6 units around: the least snap is to 16, which would make these 6 mm discs overlap;
    // the demonstrated ones are 6.04 apart and do not, so the ring has 15.
    let demo = c.demo(&[
        (on_cylinder(1.0, 20.0), 0.0, 1.0),
        (
            on_cylinder(1.0 + std::f64::consts::TAU / 15.6, 20.0),
            0.0,
            1.0,
        ),
    ]);
    let s = shortest(demo[1].uv - demo[0].uv, t).length();
    assert!(s > 6.0 && (t.length() / s).round() == 16.0, "{s}");
    let shape = disc(6.0);
    let layout = pattern::infer(&c.input(Pattern::Line, &demo, &shape)).expect("infers");
    assert_eq!(layout.report.units_around, Some(15), "{:#?}", layout.report);
    assert_eq!(layout.placements.len(), 15);
    assert_no_overlap(&layout, &shape, Some(t));
    // Smaller units take the least snap.
    let small = disc(5.0);
    let layout = pattern::infer(&c.input(Pattern::Line, &demo, &small)).expect("infers");
    assert_eq!(layout.report.units_around, Some(16));
    assert_no_overlap(&layout, &small, Some(t));
}

#[test]
fn three_units_on_a_cylinder_give_a_lattice_over_the_whole_side() {
    let c = cylinder();
    let t = c.chart.period.expect("periodic");
    let demo = c.demo(&[
        (on_cylinder(0.0, 20.0), 0.0, 1.0),
        (on_cylinder(7.0 / 15.0, 20.0), 0.0, 1.0),
        (on_cylinder(0.0, 27.0), 0.0, 1.0),
    ]);
    let shape = disc(3.0);
    let layout = pattern::infer(&c.input(Pattern::Auto, &demo, &shape)).expect("infers");
    let r = &layout.report;
    assert_eq!(r.pattern, Pattern::Grid, "{r:#?}");
    let around = (t.length() / 7.0).round() as usize;
    let [p, q] = r.snap.as_ref().expect("snapped").period_in_steps;
    assert_eq!((p.unsigned_abs() as usize, q), (around, 0));
    assert_eq!(r.units_around, Some(around as i64));
    // Rows at z = 20 ± 7j lie wholly on the side for j = -2..=2 (a unit is 3 mm across).
    assert_eq!(layout.placements.len(), 5 * around, "{r:#?}");
    assert_eq!(r.demonstrated, 3);
    // Every unit lies wholly inside: checked independently of the domain's own test.
    let (v0, v1) = c.v_range();
    for rs in rings(&layout, &shape) {
        assert!(rs[0].iter().all(|p| p.y > v0 && p.y < v1));
    }
    assert_no_overlap(&layout, &shape, Some(t));

    // The paper's modification task: only the diameter changes, and the centres stay.
    let bigger = disc(4.0);
    let resized = pattern::infer(&c.input(Pattern::Auto, &demo, &bigger)).expect("infers");
    let centres = |l: &Layout| l.placements.iter().map(|p| p.center).collect::<Vec<_>>();
    assert_eq!(centres(&layout), centres(&resized));
    assert_no_overlap(&resized, &bigger, Some(t));
}

#[test]
fn a_nearly_collinear_third_unit_makes_a_line_and_says_why() {
    let c = plate();
    let demo = c.demo(&[
        (Vec3::new(10.0, 20.0, 0.0), 0.0, 1.0),
        (Vec3::new(15.0, 20.0, 0.0), 0.0, 1.0),
        (Vec3::new(20.0, 20.3, 0.0), 0.0, 1.0),
    ]);
    let shape = disc(2.0);
    let layout = pattern::infer(&c.input(Pattern::Grid, &demo, &shape)).expect("infers");
    let r = &layout.report;
    assert_eq!(r.pattern, Pattern::Line);
    assert!(
        r.reason.as_deref().is_some_and(|s| s.contains("collinear")),
        "{r:#?}"
    );
    // Along x from 1 to 59 in steps of 5, around x = 10: 10 ± 5i in [1, 59].
    assert_eq!(layout.placements.len(), 11, "{r:#?}");
    assert_eq!(r.demonstrated, 3);
}

#[test]
fn a_rotation_progression_continues_fifteen_degrees_per_unit() {
    let c = plate();
    let demo = c.demo(&[
        (Vec3::new(10.0, 20.0, 0.0), 0.0, 1.0),
        (Vec3::new(16.0, 20.0, 0.0), 15.0, 1.0),
    ]);
    let shape = vec![PolygonWithHoles::new(vec![
        DVec2::new(-2.0, -1.0),
        DVec2::new(2.0, -1.0),
        DVec2::new(2.0, 1.0),
        DVec2::new(-2.0, 1.0),
    ])];
    let layout = pattern::infer(&c.input(Pattern::Line, &demo, &shape)).expect("infers");
    let a = demo[1].uv - demo[0].uv;
    let axis = a.y.atan2(a.x).to_degrees();
    assert!(layout.placements.len() >= 8, "{:#?}", layout.report);
    assert_eq!(layout.report.rotation_step_degrees, [15.0, 0.0]);
    for p in &layout.placements {
        let i = ((p.center - demo[0].uv).dot(a) / a.length_squared()).round();
        assert!((p.rotation - axis - 15.0 * i).abs() < 1e-9, "{p:?} at {i}");
    }
    assert_no_overlap(&layout, &shape, None);
}

#[test]
fn a_scale_progression_is_geometric() {
    let c = plate();
    let demo = c.demo(&[
        (Vec3::new(30.0, 20.0, 0.0), 0.0, 1.0),
        (Vec3::new(36.0, 20.0, 0.0), 0.0, 1.1),
    ]);
    let shape = disc(2.0);
    let layout = pattern::infer(&c.input(Pattern::Line, &demo, &shape)).expect("infers");
    let a = demo[1].uv - demo[0].uv;
    for p in &layout.placements {
        let i = ((p.center - demo[0].uv).dot(a) / a.length_squared()).round();
        assert!((p.scale - 1.1f64.powf(i)).abs() < 1e-9);
    }
}

#[test]
fn count_limits_a_line_and_a_grid() {
    let c = plate();
    let demo = c.demo(&[
        (Vec3::new(10.0, 10.0, 0.0), 0.0, 1.0),
        (Vec3::new(15.0, 10.0, 0.0), 0.0, 1.0),
        (Vec3::new(10.0, 15.0, 0.0), 0.0, 1.0),
    ]);
    let shape = disc(2.0);
    let mut input = c.input(Pattern::Line, &demo[..2], &shape);
    input.count = Some(Count::Along(4));
    let line = pattern::infer(&input).expect("infers");
    assert_eq!(line.placements.len(), 4);
    let a = demo[1].uv - demo[0].uv;
    let mut steps: Vec<f64> = line
        .placements
        .iter()
        .map(|p| (p.center - demo[0].uv).dot(a) / a.length_squared())
        .collect();
    steps.sort_by(f64::total_cmp);
    for (k, s) in steps.iter().enumerate() {
        assert!((s - k as f64).abs() < 1e-9, "{steps:?}");
    }
    let mut input = c.input(Pattern::Grid, &demo, &shape);
    input.count = Some(Count::Grid(3, 2));
    assert_eq!(pattern::infer(&input).expect("infers").placements.len(), 6);
    // Without a count the grid fills the plate: x = 10 + 5i in [1, 59], y = 10 + 5j in [1, 39].
    input.count = None;
    assert_eq!(
        pattern::infer(&input).expect("infers").placements.len(),
        11 * 7
    );
}

#[test]
fn clip_keeps_the_units_that_whole_drops_at_the_border() {
    let c = plate();
    let demo = c.demo(&[
        (Vec3::new(9.0, 9.0, 0.0), 0.0, 1.0),
        (Vec3::new(13.0, 9.0, 0.0), 0.0, 1.0),
        (Vec3::new(9.0, 13.0, 0.0), 0.0, 1.0),
    ]);
    let shape = disc(3.0);
    let whole = pattern::infer(&c.input(Pattern::Grid, &demo, &shape)).expect("infers");
    let mut input = c.input(Pattern::Grid, &demo, &shape);
    input.edge = Edge::Clip;
    let clip = pattern::infer(&input).expect("infers");
    // Centres x = 9 + 4i, y = 9 + 4j on a 60 × 40 plate, discs of radius 1.5: whole keeps
    // i = -1..=12 and j = -1..=7; clip also the discs that reach over the border, i = -2..=13
    // and j = -2..=8.
    assert_eq!(whole.placements.len(), 14 * 9, "{:#?}", whole.report);
    assert_eq!(clip.placements.len(), 16 * 11, "{:#?}", clip.report);
    assert_eq!(clip.report.dropped_outside, 0);
    // Dropped: the generated units whose centre is on the plate (i = -2..=12, j = -2..=7) but
    // whose disc is not wholly on it.
    assert_eq!(whole.report.dropped_outside, 15 * 10 - 14 * 9);
    // Independently: in the plate's own frame, whole units lie inside, clipped ones overlap.
    let (o, ex, ey) = (
        c.uv(Vec3::ZERO),
        c.uv(Vec3::new(60.0, 0.0, 0.0)),
        c.uv(Vec3::new(0.0, 40.0, 0.0)),
    );
    let (ex, ey) = ((ex - o) / 60.0, (ey - o) / 40.0);
    let frame = |p: DVec2| DVec2::new((p - o).dot(ex), (p - o).dot(ey));
    for rs in rings(&whole, &shape) {
        assert!(
            rs[0]
                .iter()
                .map(|&p| frame(p))
                .all(|q| q.x > 0.0 && q.x < 60.0 && q.y > 0.0 && q.y < 40.0)
        );
    }
    let corners = [
        DVec2::ZERO,
        DVec2::new(60.0, 0.0),
        DVec2::new(60.0, 40.0),
        DVec2::new(0.0, 40.0),
    ];
    for (rs, p) in rings(&clip, &shape).iter().zip(&clip.placements) {
        let framed: Vec<DVec2> = rs[0].iter().map(|&p| frame(p)).collect();
        let vertex_on_plate = framed
            .iter()
            .any(|q| q.x > 0.0 && q.x < 60.0 && q.y > 0.0 && q.y < 40.0);
        let corner_in_unit = corners.iter().any(|&k| ring::point_inside(k, &framed));
        assert!(
            vertex_on_plate || corner_in_unit,
            "{p:?} at {}",
            frame(p.center)
        );
    }
}

#[test]
fn a_unit_demonstrated_across_the_border_is_an_error_with_whole_and_kept_with_clip() {
    let c = plate();
    let demo = c.demo(&[(Vec3::new(0.5, 20.0, 0.0), 0.0, 1.0)]);
    let shape = disc(3.0);
    let err = pattern::infer(&c.input(Pattern::Single, &demo, &shape)).expect_err("outside");
    assert_eq!(
        err,
        pattern::PatternError::DemonstratedOutside {
            unit: 0,
            whole: true
        }
    );
    let mut input = c.input(Pattern::Single, &demo, &shape);
    input.edge = Edge::Clip;
    assert_eq!(
        pattern::infer(&input)
            .expect("clip keeps it")
            .placements
            .len(),
        1
    );
}

#[test]
fn scatter_is_deterministic_and_keeps_its_distance() {
    let c = cylinder();
    let t = c.chart.period.expect("periodic");
    let demo = c.demo(&[
        (on_cylinder(0.0, 20.0), 0.0, 1.0),
        (on_cylinder(5.0 / 15.0, 20.0), 0.0, 1.0),
    ]);
    let shape = disc(2.0);
    let run = |seed| {
        let mut input = c.input(Pattern::Scatter, &demo, &shape);
        input.seed = seed;
        pattern::infer(&input).expect("infers")
    };
    let (a, b, other) = (run(7), run(7), run(8));
    assert_eq!(a, b);
    assert_ne!(a.placements, other.placements);
    let s = shortest(demo[1].uv - demo[0].uv, t).length();
    // Blue noise at spacing s covers the side: at least a third of the densest packing.
    let area = t.length() * 40.0;
    assert!(
        a.placements.len() as f64 > area / (s * s) / 3.0,
        "{}",
        a.placements.len()
    );
    for (i, p) in a.placements.iter().enumerate() {
        for q in &a.placements[i + 1..] {
            let d = p.center - q.center;
            let d = [-1.0, 0.0, 1.0]
                .map(|k| (d + k * t).length())
                .into_iter()
                .fold(f64::INFINITY, f64::min);
            assert!(d >= s * (1.0 - 1e-12), "{d} < {s}");
        }
    }
    assert_no_overlap(&a, &shape, Some(t));
    let mut input = c.input(Pattern::Scatter, &demo, &shape);
    input.count = Some(Count::Along(10));
    assert_eq!(pattern::infer(&input).expect("infers").placements.len(), 10);
}

#[test]
fn a_stroke_places_units_by_arc_length_turning_with_it() {
    let c = plate();
    let demo = c.demo(&[
        (Vec3::new(5.0, 5.0, 0.0), 0.0, 1.0),
        (Vec3::new(9.0, 5.0, 0.0), 0.0, 1.0),
    ]);
    let stroke: Vec<DVec2> = [
        Vec3::new(5.0, 5.0, 0.0),
        Vec3::new(45.0, 5.0, 0.0),
        Vec3::new(45.0, 35.0, 0.0),
    ]
    .map(|p| c.uv(p))
    .to_vec();
    let shape = disc(2.0);
    let mut input = c.input(Pattern::Auto, &demo, &shape);
    input.stroke = Some(&stroke);
    let layout = pattern::infer(&input).expect("infers");
    assert_eq!(layout.report.pattern, Pattern::Stroke);
    // 70 mm of stroke at 4 mm: 18 units, the corner at 40 mm is unit 10.
    assert_eq!(layout.placements.len(), 18, "{:#?}", layout.report);
    assert!((layout.placements[10].center - stroke[1]).length() < 1e-6);
    let turn = layout.placements[11].rotation - layout.placements[9].rotation;
    assert!((turn.rem_euclid(360.0) - 90.0).abs() < 1e-6, "{turn}");
}

#[test]
fn on_a_tapered_annulus_the_pattern_becomes_rings() {
    let c = frustum();
    assert!(c.chart.period.is_none() && c.chart.report.seam_rotation_degrees.is_some());
    // Demonstrate opposite the cut.
    let cut = c
        .chart
        .cut_edges
        .iter()
        .flatten()
        .fold(Vec3::ZERO, |a, &v| {
            let p = c.mesh.positions[v as usize];
            a + Vec3::new(p.x, p.y, 0.0).normalize()
        });
    let phi = (-cut.y).atan2(-cut.x);
    let at = |r: f64, angle: f64, z: f64| Vec3::new(r * angle.cos(), r * angle.sin(), z);
    let demo = c.demo(&[
        (at(16.0, phi, 15.0), 0.0, 1.0),
        (at(16.0, phi + 0.3, 15.0), 0.0, 1.0),
        (at(18.0, phi, 7.5), 0.0, 1.0),
    ]);
    let shape = disc(2.0);
    let layout = pattern::infer(&c.input(Pattern::Grid, &demo, &shape)).expect("infers");
    let r = &layout.report;
    assert!(r.notes.iter().any(|n| n.contains("tapered")), "{r:#?}");
    assert!(r.rings.len() >= 3, "{r:#?}");
    // The cone's apex is 75 above the base, its slant 31.05 per 8 of radius: a ring of radius
    // ρ in the sector is a circle of radius ρ·8/31.05 on the cone, and holds a whole number of
    // units at the first ring's spacing, which is the demonstrated one snapped.
    let sin = 8.0 / (30.0f64 * 30.0 + 64.0).sqrt();
    let s = r.spacing[0];
    let a = (demo[1].uv - demo[0].uv).length();
    assert!(
        (s - a).abs() < 0.5 * a / r.rings[0].around as f64 + 0.01 * a,
        "{s} vs {a}"
    );
    for ring in &r.rings {
        let circumference = std::f64::consts::TAU * ring.radius * sin;
        assert!(
            (ring.around as f64 - circumference / s).abs() < 0.5 + 0.02 * ring.around as f64,
            "{ring:?}: {circumference} / {s}"
        );
    }
    // Ring by ring: the rings whose units fit between the frustum's rims (radii 12 and 20 on
    // the cone, 1 mm of disc either side) have every unit but at most one (on the cut); no unit
    // lies off a ring.
    let apex = DVec2::from(r.sector_apex.expect("an apex"));
    let mut seen = 0;
    for ring in &r.rings {
        let on: usize = layout
            .placements
            .iter()
            .filter(|p| (p.center.distance(apex) - ring.radius).abs() < 1e-6)
            .count();
        seen += on;
        let (inner, outer) = ((ring.radius - 1.0) * sin, (ring.radius + 1.0) * sin);
        if inner > 12.05 && outer < 19.95 {
            assert!(on as i64 >= ring.around - 1, "{ring:?}: {on}");
        }
        assert!(on as i64 <= ring.around);
    }
    assert_eq!(seen, layout.placements.len());
    assert!(seen >= 50, "{r:#?}");
    let region = UvRegion {
        faces: &c.chart.faces,
        corner_uv: &c.chart.corner_uv,
    };
    let placed = pattern::placed(&layout, &shape, &c.chart);
    assert_eq!(placed.len(), layout.placements.len());
    imprint(&c.mesh, &region, &placed, &ImprintOptions::DEFAULT).expect("imprints");
    assert_no_overlap(&layout, &shape, None);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]

    /// Any grid demonstrated on the plate, with units smaller than its steps: every unit lies
    /// wholly on the plate (checked in the plate's own frame) and no two overlap.
    #[test]
    fn any_grid_on_the_plate_fits_and_does_not_overlap(
        x in 15.0f64..45.0,
        y in 12.0f64..28.0,
        angle in 0.0f64..std::f64::consts::TAU,
        step in 3.0f64..7.0,
        skew in 50.0f64..130.0,
        ratio in 0.8f64..1.5,
        rotation in -30.0f64..30.0,
    ) {
        let c = plate();
        let p0 = Vec3::new(x, y, 0.0);
        let d1 = DVec2::from_angle(angle) * step;
        let d2 = DVec2::from_angle(angle + skew.to_radians()) * step * ratio;
        let demo = c.demo(&[
            (p0, 0.0, 1.0),
            (p0 + Vec3::new(d1.x, d1.y, 0.0), rotation, 1.0),
            (p0 + Vec3::new(d2.x, d2.y, 0.0), 0.0, 1.0),
        ]);
        // A square whose circumradius is under a third of the shortest lattice distance.
        let shortest = step * ratio.min(1.0) * skew.to_radians().sin();
        let h = shortest / 3.0 / std::f64::consts::SQRT_2;
        let shape = vec![PolygonWithHoles::new(vec![
            DVec2::new(-h, -h),
            DVec2::new(h, -h),
            DVec2::new(h, h),
            DVec2::new(-h, h),
        ])];
        let layout = pattern::infer(&c.input(Pattern::Grid, &demo, &shape)).expect("infers");
        proptest::prop_assert!(layout.placements.len() >= 3);
        let (o, ex, ey) = (
            c.uv(Vec3::ZERO),
            c.uv(Vec3::new(60.0, 0.0, 0.0)),
            c.uv(Vec3::new(0.0, 40.0, 0.0)),
        );
        let (ex, ey) = ((ex - o) / 60.0, (ey - o) / 40.0);
        for rs in rings(&layout, &shape) {
            for p in &rs[0] {
                let q = DVec2::new((*p - o).dot(ex), (*p - o).dot(ey));
                proptest::prop_assert!(q.x > -1e-9 && q.x < 60.0 + 1e-9 && q.y > -1e-9 && q.y < 40.0 + 1e-9, "{q}");
            }
        }
        assert_no_overlap(&layout, &shape, None);
    }
}

#[test]
fn a_snap_beyond_the_limit_leaves_the_grid_unwrapped_and_apart_at_the_seam() {
    let c = cylinder();
    let t = c.chart.period.expect("periodic");
    // A step of 2/7 of the way round: wrapping takes 4 steps round, each 12.5% shorter.
    let around = std::f64::consts::TAU * 2.0 / 7.0;
    let demo = c.demo(&[
        (on_cylinder(0.0, 20.0), 0.0, 1.0),
        (on_cylinder(around, 20.0), 0.0, 1.0),
        (on_cylinder(0.0, 27.0), 0.0, 1.0),
    ]);
    let shape = disc(3.0);
    let snapped = pattern::infer(&c.input(Pattern::Grid, &demo, &shape)).expect("infers");
    let change = snapped
        .report
        .snap
        .as_ref()
        .expect("snapped")
        .relative_change;
    assert!((change - 0.125).abs() < 1e-3, "{change}");
    // Under a limit of 10% it does not wrap.
    let mut input = c.input(Pattern::Grid, &demo, &shape);
    input.options = PatternOptions {
        max_snap: 0.1,
        ..PatternOptions::DEFAULT
    };
    let layout = pattern::infer(&input).expect("infers");
    let r = &layout.report;
    assert!(r.snap.is_none(), "{r:#?}");
    assert!(
        r.notes.iter().any(|n| n.contains("does not wrap")),
        "{:?}",
        r.notes
    );
    assert_eq!(r.demonstrated, 3);
    // The demonstrated steps are kept: 3 units round where 3.5 would fit, and no unit
    // overlaps another across the seam.
    let a = shortest(demo[1].uv - demo[0].uv, t);
    assert!((r.spacing[0] - a.length()).abs() < 1e-9, "{r:#?}");
    let row = |l: &Layout| {
        (l.placements.iter())
            .filter(|p| (p.center.y - demo[0].uv.y).abs() < 1e-6)
            .count()
    };
    assert_eq!(row(&layout) + 1, row(&snapped));
    assert_no_overlap(&layout, &shape, Some(t));
}
