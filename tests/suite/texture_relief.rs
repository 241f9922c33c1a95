//! Relief profiles on imprinted meshes (closed, oriented, free of self-intersections, with the
//! volumes their profiles predict), and the checks that name a unit whose extrusion breaks the
//! solid.

use crate::common;

use common::texture::{area2, assert_solid, circle, cylinder_side, plane_region, unit, unit_id};
use glam::DVec2;
use tabby::hints::Profile;
use tabby::mesh::validate::{ValidateOptions, validate};
use tabby::mesh::{Mesh, Vec3, primitives};
use tabby::texture::relief::relief_counted;
use tabby::texture::{ReliefError, ReliefOptions, SeparateError, UvRegion, relief, separate};

/// A 20 × 20 × `t` plate; its top at z = t.
/// A 20 × 20 plate `t` thick, charted by its top face.
struct Plate {
    mesh: Mesh,
    faces: Vec<u32>,
    uvs: Vec<[DVec2; 3]>,
}

impl Plate {
    fn new(t: f64) -> Plate {
        let mesh = primitives::cube(1.0)
            .transformed(|p| Vec3::new(20.0 * p.x, 20.0 * p.y, t * p.z), false);
        let (faces, uvs) = plane_region(&mesh, t);
        Plate { mesh, faces, uvs }
    }

    fn region(&self) -> UvRegion<'_> {
        UvRegion {
            faces: &self.faces,
            corner_uv: &self.uvs,
        }
    }
}

fn options(depth: f64, profile: Profile) -> ReliefOptions {
    ReliefOptions {
        depth,
        profile,
        ..ReliefOptions::DEFAULT
    }
}

#[test]
fn every_profile_on_a_plate_stays_a_clean_solid_with_its_volume() {
    let plate = Plate::new(4.0);
    let (mesh, region) = (&plate.mesh, plate.region());
    let (r, n) = (3.0, 96);
    let ring = circle(DVec2::new(10.0, 10.0), r, n);
    let area = area2(&ring) / 2.0;
    // The polygon's inradius (apothem); the profiles are measured from it.
    let ri = r * (std::f64::consts::PI / n as f64).cos();
    let v0 = mesh.signed_volume();
    for depth in [1.0, -1.0] {
        for (profile, exact) in [
            (Profile::Flat, area * depth),
            // A frustum of heights min(d, h): radii ri and ri − h.
            (Profile::Chamfer, {
                let (a, b) = (ri, ri - depth.abs());
                std::f64::consts::PI * depth / 3.0 * (a * a + a * b + b * b)
            }),
            (Profile::Cone, area * depth / 3.0),
            (Profile::Dome, 2.0 * area * depth / 3.0),
        ] {
            let out = relief(
                mesh,
                &region,
                &[unit(ring.clone())],
                &options(depth, profile),
            )
            .unwrap_or_else(|e| panic!("{profile:?} {depth}: {e}"));
            assert_solid(&out.mesh);
            let dv = out.mesh.signed_volume() - v0;
            // Flat is exact; the others sample the profile at rings and vertices (see the
            // fidelity tests for the tolerance).
            let tol = if profile == Profile::Flat { 1e-9 } else { 0.03 };
            assert!(
                (dv - exact).abs() <= tol * exact.abs(),
                "{profile:?} {depth}: {dv} vs {exact}"
            );
            assert_eq!(out.shapes.len(), 1);
            assert!((out.shapes[0].footprint_area - area).abs() < 1e-9 * area);
            assert!(
                profile == Profile::Flat || out.shapes[0].rings >= 1,
                "{profile:?}"
            );
        }
    }
}

#[test]
fn a_thin_unit_whose_insets_vanish_still_gets_its_profile() {
    let plate = Plate::new(4.0);
    let (mesh, region) = (&plate.mesh, plate.region());
    // 6 × 0.1: inradius 0.05, far below the ring spacing and the depth.
    let bar = vec![
        DVec2::new(7.0, 10.0),
        DVec2::new(13.0, 10.0),
        DVec2::new(13.0, 10.1),
        DVec2::new(7.0, 10.1),
    ];
    // Away from its ends the bar's cross-section is a triangle of width 0.1: of height 0.05
    // (chamfer, slope 1) or 0.5 (cone, a ridge), or a half ellipse of height 0.5 (dome).
    let area = 0.6;
    for (profile, exact) in [
        (Profile::Chamfer, area * 0.05 / 2.0),
        (Profile::Cone, area * 0.5 / 2.0),
        (Profile::Dome, area * 0.5 * std::f64::consts::FRAC_PI_4),
    ] {
        let out = relief(mesh, &region, &[unit(bar.clone())], &options(0.5, profile)).unwrap();
        assert_solid(&out.mesh);
        let s = &out.shapes[0];
        assert!((s.inradius - 0.05).abs() < 1e-3, "{}", s.inradius);
        let dv = out.mesh.signed_volume() - mesh.signed_volume();
        assert!(
            (dv - exact).abs() < 0.05 * exact,
            "{profile:?}: {dv} vs {exact}"
        );
    }
}

#[test]
fn a_dome_on_a_fine_grid_is_triangulated_by_itself_not_cut_by_every_grid_edge() {
    // A 20 × 20 × 4 box whose faces are 40 × 40 grids: a 6 mm dome covers about 140 cells, and
    // each of its rings crosses dozens of grid edges.
    let mesh = primitives::grid_box(40, Vec3::new(20.0, 20.0, 4.0));
    let (faces, uvs) = plane_region(&mesh, 4.0);
    let region = UvRegion {
        faces: &faces,
        corner_uv: &uvs,
    };
    let dome = unit(circle(DVec2::new(10.1, 9.9), 3.0, 96));
    let out = relief(&mesh, &region, &[dome], &options(1.0, Profile::Dome)).unwrap();
    assert_solid(&out.mesh);
    assert!(out.shapes[0].rings >= 6, "{:?}", out.shapes[0]);
    // The base's vertices under the dome off its boundary must be the rings' own corners: none
    // lies on a grid line (x or y a multiple of 0.5), where a ring's crossing of a grid edge
    // would be, and the plate is flat, so no grid vertex (on two grid lines) is kept.
    let on_boundary: std::collections::HashSet<u32> =
        out.boundary_loops.iter().flatten().copied().collect();
    let mut under: Vec<u32> = (out.base.triangles.iter().zip(&out.base_inside))
        .filter(|(_, inside)| **inside)
        .flat_map(|(t, _)| *t)
        .filter(|&v| !on_boundary.contains(&v))
        .collect();
    under.sort_unstable();
    under.dedup();
    let on_grid_line = |x: f64| ((2.0 * x).round() - 2.0 * x).abs() < 1e-9;
    let lines = |v: u32| {
        let p = out.base.positions[v as usize];
        u32::from(on_grid_line(p.x)) + u32::from(on_grid_line(p.y))
    };
    let crossings = under.iter().filter(|&&v| lines(v) == 1).count();
    let grid_vertices = under.iter().filter(|&&v| lines(v) == 2).count();
    assert!(under.len() > 50, "{} ring corners", under.len());
    assert!(
        crossings <= under.len() / 50,
        "{crossings} of {} vertices under the dome lie on grid edges",
        under.len()
    );
    assert_eq!(
        grid_vertices, 0,
        "grid vertices kept under a dome on a flat plate"
    );
    // Every vertex is used: the grid's vertices under the dome are gone from the mesh.
    let mut used = vec![false; out.mesh.positions.len()];
    out.mesh
        .triangles
        .iter()
        .flatten()
        .for_each(|&v| used[v as usize] = true);
    assert!(
        used.iter().all(|&u| u),
        "an unused vertex is left in the mesh"
    );
    // The rings' corners plus the boundary: about two triangles per vertex.
    let inside_faces = out.base_inside.iter().filter(|&&i| i).count();
    let vertices = under.len() + on_boundary.len();
    assert!(
        inside_faces <= 2 * vertices,
        "{inside_faces} faces for {vertices} vertices"
    );
}

#[test]
fn a_dome_on_long_slivers_is_triangulated_from_its_outline_and_keeps_its_volume() {
    // A cylinder's side of 4096 slivers, each 0.03 wide and 1 long: a 0.8 mm dome's outline
    // crosses about 26 of them, its rings cut none.
    let (mesh, faces, uvs) = cylinder_side(10.0, 2048, 1);
    let region = UvRegion {
        faces: &faces,
        corner_uv: &uvs,
    };
    let ring = circle(DVec2::new(5.0, 0.5), 0.4, 64);
    let area = area2(&ring) / 2.0;
    let (out, counts) =
        relief_counted(&mesh, &region, &[unit(ring)], &options(0.3, Profile::Dome)).unwrap();
    assert_solid(&out.mesh);
    assert_eq!(
        (counts.by_outline, counts.imprinted, counts.retried),
        (1, 0, false),
        "{counts:?}"
    );
    // The patch holds the outline's crossings and the rings' corners, no pieces of slivers
    // between rings: about two triangles per vertex of the patch.
    let inside: Vec<[u32; 3]> = (out.base.triangles.iter().zip(&out.base_inside))
        .filter(|(_, i)| **i)
        .map(|(t, _)| *t)
        .collect();
    let mut vertices: Vec<u32> = inside.iter().flatten().copied().collect();
    vertices.sort_unstable();
    vertices.dedup();
    assert!(inside.len() <= 2 * vertices.len(), "{} faces", inside.len());
    // A dome's volume is two thirds of its footprint times its height, within the sampling.
    let dv = out.mesh.signed_volume() - mesh.signed_volume();
    let exact = 2.0 * area * 0.3 / 3.0;
    assert!((dv - exact).abs() < 0.05 * exact, "{dv} vs {exact}");
}

#[test]
fn a_footprint_whose_rings_leave_the_region_has_its_rings_imprinted() {
    // A dome cut by the region's border (the plate's top edge at x = 20): its inset rings cross
    // the border, so its footprint cannot be triangulated by itself; its rings are imprinted
    // with the mesh, and the other dome is made from its outline.
    let plate = Plate::new(4.0);
    let (mesh, region) = (&plate.mesh, plate.region());
    let units = [
        unit_id(0, circle(DVec2::new(19.0, 10.0), 2.0, 48)),
        unit_id(1, circle(DVec2::new(8.0, 10.0), 2.0, 48)),
    ];
    let (out, counts) =
        relief_counted(mesh, &region, &units, &options(0.5, Profile::Cone)).unwrap();
    assert_solid(&out.mesh);
    assert_eq!((counts.by_outline, counts.imprinted), (1, 1), "{counts:?}");
    // Both patches rise to most of the depth.
    for s in &out.shapes {
        assert!(s.top_area > s.footprint_area, "{s:?}");
    }
}

#[test]
fn overlapping_units_merge_and_the_shape_names_both() {
    let plate = Plate::new(4.0);
    let (mesh, region) = (&plate.mesh, plate.region());
    let units = [
        unit_id(3, circle(DVec2::new(9.0, 10.0), 2.0, 48)),
        unit_id(5, circle(DVec2::new(11.0, 10.0), 2.0, 48)),
    ];
    for profile in [Profile::Flat, Profile::Dome] {
        let out = relief(mesh, &region, &units, &options(0.6, profile)).unwrap();
        assert_solid(&out.mesh);
        assert_eq!(out.shapes.len(), 1);
        assert_eq!(out.shapes[0].units, vec![3, 5]);
    }
}

/// Regression: an emboss pocket cut at the region's border where the neighbouring face
/// continues in the wall's direction (a pocket at a cube's edge) put its wall on the side face
/// and the solid intersected itself. It is now refused before output, naming the unit.
#[test]
fn an_emboss_pocket_at_a_cube_edge_is_refused_naming_the_unit() {
    let plate = Plate::new(4.0);
    let (mesh, region) = (&plate.mesh, plate.region());
    let sq = vec![
        DVec2::new(18.0, 8.0),
        DVec2::new(22.0, 8.0),
        DVec2::new(22.0, 12.0),
        DVec2::new(18.0, 12.0),
    ];
    let units = [
        unit_id(1, circle(DVec2::new(5.0, 5.0), 1.0, 24)),
        unit_id(7, sq),
    ];
    let e = relief(mesh, &region, &units, &options(-1.0, Profile::Flat)).unwrap_err();
    match e {
        ReliefError::BorderWall { unit, .. } => assert_eq!(unit, 7),
        other => panic!("{other}"),
    }
    // Without the border check the same pocket is caught as a self-intersection.
    // The bump at the same place is fine: its wall rises from the edge into the air.
    let out = relief(mesh, &region, &units, &options(1.0, Profile::Flat)).unwrap();
    assert_solid(&out.mesh);
}

#[test]
fn an_emboss_deeper_than_the_plate_is_refused_naming_the_unit() {
    let plate = Plate::new(0.8);
    let (mesh, region) = (&plate.mesh, plate.region());
    let units = [
        unit_id(2, circle(DVec2::new(5.0, 5.0), 1.5, 24)),
        unit_id(9, circle(DVec2::new(12.0, 12.0), 1.5, 24)),
    ];
    for profile in [Profile::Flat, Profile::Cone] {
        let e = relief(mesh, &region, &units, &options(-1.2, profile)).unwrap_err();
        match e {
            ReliefError::SelfIntersection { unit, .. } => assert!(unit == 2 || unit == 9),
            other => panic!("{other}"),
        }
        // Shallower than the plate: fine.
        let out = relief(mesh, &region, &units, &options(-0.5, profile)).unwrap();
        assert_solid(&out.mesh);
    }
}

#[test]
fn error_ring_spacing() {
    let plate = Plate::new(4.0);
    let (mesh, region) = (&plate.mesh, plate.region());
    let o = ReliefOptions {
        ring_spacing: 0.0,
        ..options(0.5, Profile::Dome)
    };
    let e = relief(
        mesh,
        &region,
        &[unit(circle(DVec2::splat(10.0), 1.0, 12))],
        &o,
    )
    .unwrap_err();
    assert_eq!(e, ReliefError::RingSpacing { spacing: 0.0 });
}

/// The volume of a closed mesh and its connected components, after our validator passes it.
fn solid_parts(mesh: &Mesh) -> (f64, usize) {
    assert_solid(mesh);
    let report = validate(mesh, &ValidateOptions::DEFAULT);
    (report.volume, report.component_count)
}

#[test]
fn a_separated_relief_is_two_solids_whose_volumes_add_up() {
    let plate = Plate::new(4.0);
    let (mesh, region) = (&plate.mesh, plate.region());
    let units = [
        unit_id(0, circle(DVec2::new(5.0, 5.0), 2.0, 48)),
        unit_id(1, circle(DVec2::new(12.0, 12.0), 3.0, 7)),
        // Cut at the plate's edge, so its wall stands on the border.
        unit_id(2, circle(DVec2::new(19.5, 5.0), 1.5, 24)),
    ];
    for profile in [
        Profile::Flat,
        Profile::Chamfer,
        Profile::Cone,
        Profile::Dome,
    ] {
        let out = relief(mesh, &region, &units, &options(0.8, profile)).unwrap();
        let whole = out.mesh.signed_volume();
        let shapes = out.shapes.len();
        let footprint: f64 = out.shapes.iter().map(|s| s.footprint_area).sum();
        let parts = separate(out).unwrap();
        let (base, base_components) = solid_parts(&parts.base);
        let (texture, texture_components) = solid_parts(&parts.texture);
        assert_eq!(base_components, 1, "{profile:?}");
        assert_eq!(
            texture_components, shapes,
            "{profile:?}: one solid per bump"
        );
        assert!(
            (base - mesh.signed_volume()).abs() < 1e-9 * base,
            "{profile:?}: the base is the plate"
        );
        assert!(
            (base + texture - whole).abs() < 1e-9 * whole,
            "{profile:?}: {base} + {texture} vs {whole}"
        );
        // The cap is the footprint facing into the base: all of it for the flat profile;
        // the others leave out the footprint faces that do not move.
        let cap: f64 = parts
            .texture
            .triangles
            .iter()
            .enumerate()
            .filter(|(f, _)| parts.texture.face_cross(*f).z < 0.0)
            .map(|(f, _)| parts.texture.face_cross(f).length() / 2.0)
            .sum();
        let tolerance = 1e-9 * footprint;
        assert!(
            if profile == Profile::Flat {
                (cap - footprint).abs() < tolerance
            } else {
                cap > 0.5 * footprint && cap < footprint + tolerance
            },
            "{profile:?}: cap {cap} vs footprint {footprint}"
        );
        let inside = parts.footprint.iter().filter(|i| **i).count();
        assert!(inside > 0 && parts.footprint.len() == parts.base.triangles.len());
        assert_eq!(parts.base_origin.len(), parts.base.triangles.len());
    }
}

/// Regression (found by the proptest below): two units that barely overlap meet in a neck
/// narrower than the first inset. An edge across the neck had both ends on the boundary, so
/// the cone profile left it on the surface while the faces on both sides rose; separated, it
/// was an edge of four faces. Such chords are now split, and the neck rises.
#[test]
fn a_neck_between_barely_overlapping_units_separates_into_one_solid() {
    let plate = Plate::new(4.0);
    let (mesh, region) = (&plate.mesh, plate.region());
    let units = [
        unit_id(
            0,
            circle(
                DVec2::new(7.842901928800872, 10.19390776519827),
                1.6543595455972382,
                23,
            ),
        ),
        unit_id(
            1,
            circle(
                DVec2::new(7.628231330030305, 12.809633358339754),
                0.9822770664563132,
                17,
            ),
        ),
    ];
    for profile in [Profile::Cone, Profile::Dome, Profile::Chamfer] {
        let out = relief(mesh, &region, &units, &options(0.1, profile)).unwrap();
        assert_solid(&out.mesh);
        assert_eq!(out.shapes.len(), 1, "the two units merge");
        let parts = separate(out).unwrap();
        let (_, components) = solid_parts(&parts.texture);
        assert_eq!(components, 1, "{profile:?}");
    }
}

#[test]
fn an_emboss_cannot_be_separated() {
    let plate = Plate::new(4.0);
    let (mesh, region) = (&plate.mesh, plate.region());
    let out = relief(
        mesh,
        &region,
        &[unit(circle(DVec2::splat(10.0), 2.0, 24))],
        &options(-0.5, Profile::Flat),
    )
    .unwrap();
    assert_eq!(
        separate(out).unwrap_err(),
        SeparateError::NotRaised { depth: -0.5 }
    );
}

fn profile_of(i: u8) -> Profile {
    [
        Profile::Flat,
        Profile::Chamfer,
        Profile::Cone,
        Profile::Dome,
    ][i as usize % 4]
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]

    /// Random, possibly overlapping circles and polygons with any profile and depth: the
    /// result is a clean solid whose volume moves in the depth's direction.
    #[test]
    fn random_reliefs_stay_clean_solids(
        spots in proptest::collection::vec((2.0f64..18.0, 2.0f64..18.0, 0.3f64..2.0, 3usize..40), 1..6),
        depth in proptest::prop_oneof![0.1f64..1.5, -1.5f64..-0.1],
        profile in 0u8..4,
    ) {
        let plate = Plate::new(4.0);
        let (mesh, region) = (&plate.mesh, plate.region());
        let units: Vec<_> = spots
            .iter()
            .enumerate()
            .map(|(i, &(x, y, r, n))| unit_id(i as u32, circle(DVec2::new(x, y), r, n)))
            .collect();
        let out = relief(mesh, &region, &units, &options(depth, profile_of(profile)))
            .map_err(|e| proptest::test_runner::TestCaseError::fail(e.to_string()))?;
        assert_solid(&out.mesh);
        let dv = out.mesh.signed_volume() - mesh.signed_volume();
        proptest::prop_assert!(dv * depth > 0.0, "{dv} for depth {depth}");
        let footprint: f64 = out.shapes.iter().map(|s| s.footprint_area).sum();
        proptest::prop_assert!(dv.abs() <= footprint * depth.abs() * (1.0 + 1e-9));
        // Bumps separate into the base and the texture, whose volumes add up to the whole.
        if depth > 0.0 {
            let whole = out.mesh.signed_volume();
            let shapes = out.shapes.len();
            let parts = separate(out).map_err(|e| proptest::test_runner::TestCaseError::fail(e.to_string()))?;
            let (base, _) = solid_parts(&parts.base);
            let (texture, components) = solid_parts(&parts.texture);
            proptest::prop_assert_eq!(components, shapes);
            proptest::prop_assert!((base + texture - whole).abs() < 1e-9 * whole);
        }
    }
}
