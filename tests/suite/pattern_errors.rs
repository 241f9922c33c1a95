//! One test per [`PatternError`] variant: bad input is an error value, never a panic.

use crate::common;
use glam::DVec2;
use tabby::hints::{Count, Edge, Pattern};
use tabby::mesh::Mesh;
use tabby::param::{Chart, ChartOptions, chart};
use tabby::pattern::{Demonstrated, PatternError, PatternInput, PatternOptions, infer};
use tabby::shape::PolygonWithHoles;

/// A flat 20 × 20 plate of 10 × 10 squares, and its chart.
fn plate() -> (Mesh, Chart) {
    let mesh = common::flat_grid(10, 10, 2.0);
    let all: Vec<u32> = (0..mesh.triangles.len() as u32).collect();
    let c = chart(&mesh, &all, &ChartOptions::DEFAULT).expect("plate charts");
    (mesh, c)
}

fn square(s: f64) -> Vec<PolygonWithHoles> {
    vec![PolygonWithHoles::new(vec![
        DVec2::new(-s, -s),
        DVec2::new(s, -s),
        DVec2::new(s, s),
        DVec2::new(-s, s),
    ])]
}

/// The centre of the chart's UV box, and three units around it 3 apart.
fn units(c: &Chart) -> Vec<Demonstrated> {
    let (lo, hi) = c.corner_uv.iter().flatten().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(l, h), p| (l.min(*p), h.max(*p)),
    );
    let m = (lo + hi) / 2.0;
    [m, m + DVec2::new(3.0, 0.0), m + DVec2::new(0.0, 3.0)]
        .map(|uv| Demonstrated {
            uv,
            rotation: 0.0,
            scale: 1.0,
        })
        .to_vec()
}

/// Runs `infer` on the plate after `edit` changes the input.
fn run(edit: impl FnOnce(&mut PatternInput)) -> Result<usize, PatternError> {
    let (mesh, c) = plate();
    let demo = units(&c);
    let shape = square(0.5);
    let mut input = PatternInput {
        pattern: Pattern::Auto,
        count: None,
        edge: Edge::Whole,
        demonstrated: &demo,
        stroke: None,
        first_axis: DVec2::X,
        shape: &shape,
        mesh: &mesh,
        chart: &c,
        seed: 3,
        options: PatternOptions::DEFAULT,
    };
    edit(&mut input);
    infer(&input).map(|l| l.placements.len())
}

#[test]
fn the_baseline_input_is_valid() {
    assert!(run(|_| {}).expect("a grid") > 9);
}

#[test]
fn no_demonstration() {
    assert_eq!(
        run(|i| i.demonstrated = &[]),
        Err(PatternError::NoDemonstration)
    );
}

#[test]
fn invalid_demonstration() {
    let bad = [Demonstrated {
        uv: DVec2::ZERO,
        rotation: 0.0,
        scale: -1.0,
    }];
    let err = run(|i| i.demonstrated = Box::leak(Box::new(bad))).expect_err("bad scale");
    assert!(matches!(
        err,
        PatternError::InvalidDemonstration {
            unit: 0,
            what: "scale",
            ..
        }
    ));
    let nan = [Demonstrated {
        uv: DVec2::new(f64::NAN, 0.0),
        rotation: 0.0,
        scale: 1.0,
    }];
    let err = run(|i| i.demonstrated = Box::leak(Box::new(nan))).expect_err("NaN");
    assert!(matches!(
        err,
        PatternError::InvalidDemonstration { what: "uv", .. }
    ));
}

#[test]
fn invalid_first_axis() {
    let err = run(|i| {
        i.demonstrated = &i.demonstrated[..1];
        i.first_axis = DVec2::ZERO;
    });
    assert_eq!(err, Err(PatternError::InvalidFirstAxis { x: 0.0, y: 0.0 }));
}

#[test]
fn too_few_units() {
    let err = run(|i| {
        i.pattern = Pattern::Grid;
        i.demonstrated = &i.demonstrated[..2];
    });
    assert_eq!(
        err,
        Err(PatternError::TooFewUnits {
            pattern: "grid",
            needed: 3,
            got: 2
        })
    );
}

#[test]
fn coincident_units() {
    let (_, c) = plate();
    let mut demo = units(&c);
    demo[1].uv = demo[0].uv;
    let err = run(|i| i.demonstrated = Box::leak(demo.into_boxed_slice()));
    assert!(matches!(
        err,
        Err(PatternError::CoincidentUnits {
            first: 0,
            second: 1,
            ..
        })
    ));
}

#[test]
fn no_stroke() {
    assert_eq!(
        run(|i| i.pattern = Pattern::Stroke),
        Err(PatternError::NoStroke)
    );
    let one = [DVec2::ZERO, DVec2::ZERO];
    let err = run(|i| {
        i.pattern = Pattern::Stroke;
        i.stroke = Some(Box::leak(Box::new(one)));
    });
    assert_eq!(err, Err(PatternError::NoStroke));
}

#[test]
fn non_finite_stroke() {
    let s = [DVec2::ZERO, DVec2::new(f64::INFINITY, 0.0)];
    let err = run(|i| i.stroke = Some(Box::leak(Box::new(s))));
    assert_eq!(err, Err(PatternError::NonFiniteStroke { point: 1 }));
}

#[test]
fn count_below_demonstrated() {
    let err = run(|i| i.count = Some(Count::Grid(3, 1)));
    assert_eq!(
        err,
        Err(PatternError::CountBelowDemonstrated {
            axis: 1,
            count: 1,
            needed: 2
        })
    );
}

#[test]
fn count_not_applicable() {
    let err = run(|i| {
        i.pattern = Pattern::Single;
        i.count = Some(Count::Along(4));
    });
    assert_eq!(
        err,
        Err(PatternError::CountNotApplicable {
            pattern: "single",
            given: "[4]".into()
        })
    );
}

#[test]
fn empty_shape() {
    assert_eq!(run(|i| i.shape = &[]), Err(PatternError::EmptyShape));
}

#[test]
fn empty_chart() {
    let (_, mut c) = plate();
    c.corner_uv.pop();
    let err = run(|i| i.chart = Box::leak(Box::new(c)));
    assert_eq!(
        err,
        Err(PatternError::EmptyChart {
            faces: 200,
            uvs: 199
        })
    );
}

#[test]
fn chart_mismatch() {
    let (_, mut c) = plate();
    c.faces[5] = 10_000;
    let err = run(|i| i.chart = Box::leak(Box::new(c)));
    assert_eq!(err, Err(PatternError::ChartMismatch { face: 10_000 }));
}

#[test]
fn demonstrated_outside() {
    // The third unit moved onto a corner of the plate: half of it hangs over the border.
    let (_, c) = plate();
    let mut demo = units(&c);
    let corner = c.corner_uv[0][0];
    demo[2].uv = corner;
    let err = run(|i| i.demonstrated = Box::leak(demo.into_boxed_slice()));
    assert_eq!(
        err,
        Err(PatternError::DemonstratedOutside {
            unit: 2,
            whole: true
        })
    );
}

#[test]
fn too_many_units() {
    let err = run(|i| {
        i.options = PatternOptions {
            max_units: 10,
            ..PatternOptions::DEFAULT
        };
    });
    assert!(matches!(
        err,
        Err(PatternError::TooManyUnits { limit: 10, .. })
    ));
    let err = run(|i| {
        i.pattern = Pattern::Scatter;
        i.options = PatternOptions {
            max_units: 10,
            ..PatternOptions::DEFAULT
        };
    });
    assert!(matches!(
        err,
        Err(PatternError::TooManyUnits { limit: 10, .. })
    ));
}
