//! The integration tests, as one binary (one link of the crate instead of one per file): a
//! module per area under `suite/`, helpers shared by them in `common/`.
//!
//! Run one area with `cargo nextest run -E 'test(/^suite::apply_cli::/)'` (or
//! `cargo test --test tests suite::apply_cli::`).
//!
//! The root is `tests.rs`, not `main.rs`: proptest keeps a module's regressions beside its
//! source (`suite/texture_relief.proptest-regressions`) only when no `main.rs` or `lib.rs`
//! lies in a folder above it; it would otherwise look in a `proptest-regressions/` folder.

mod common;

mod suite {
    mod apply_cli;
    mod apply_dropped;
    mod apply_patterns;
    mod apply_points;
    mod apply_separate;
    mod check_vs_trimesh;
    mod cli;
    mod closed_shapes;
    mod confinement;
    mod convert_external;
    mod edit_browser;
    mod edit_connections;
    mod edit_page;
    mod edit_paint;
    mod edit_server;
    mod edit_upload;
    mod examples;
    mod freecad_macro;
    mod hints_errors;
    mod hints_parse;
    mod param_charts;
    mod param_errors;
    mod pattern_errors;
    mod pattern_infer;
    mod random_demos;
    mod readers_mutation;
    mod readers_paper;
    mod region_auto;
    mod scad_flow;
    mod shape_primitives;
    mod shape_svg;
    mod slicer_bambu;
    mod slicer_extruder;
    mod slicer_orca;
    mod slicer_project;
    mod slicer_prusa_parts;
    mod suggest_cli;
    mod texture_extrude;
    mod texture_fidelity;
    mod texture_fill;
    mod texture_height;
    mod texture_hole;
    mod texture_imprint;
    mod texture_relief;
    mod threemf_compat;
    mod threemf_errors;
    mod threemf_external;
    mod threemf_roundtrip;
    mod threemf_samples;
    mod threemf_write;
    mod true_size;
    mod user_study;
    mod validate_bvh;
    mod validate_mesh;
    mod verify_manifold;
    mod watch_daemon;
    mod watch_full_disk;
    mod watch_machinery;
    mod watch_print_server;
}
