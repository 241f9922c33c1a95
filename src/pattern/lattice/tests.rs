use super::*;

#[test]
fn a_line_around_snaps_to_a_whole_count() {
    let t = DVec2::new(100.0, 0.0);
    let (a, b, pq) = snap(DVec2::new(9.7, 0.3), None, t).expect("wraps");
    assert!(b.is_none());
    assert_eq!(pq, [10, 0]);
    assert!((a - DVec2::new(10.0, 0.0)).length() < 1e-12);
    // Running across the chart, it does not wrap.
    assert!(snap(DVec2::new(1.0, 5.0), None, t).is_none());
}

#[test]
fn a_lattice_snaps_so_the_period_is_a_lattice_vector() {
    let t = DVec2::new(94.2, 0.0);
    let (a, b) = (DVec2::new(6.1, 0.2), DVec2::new(3.0, 5.0));
    let (a2, b2, [p, q]) = snap(a, Some(b), t).expect("snaps");
    let b2 = b2.expect("grid");
    assert!((p as f64 * a2 + q as f64 * b2 - t).length() < 1e-9);
    // The correction is small compared with the steps.
    assert!(
        (a2 - a).length() < 0.5 && (b2 - b).length() < 0.5,
        "{a2} {b2}"
    );
}
