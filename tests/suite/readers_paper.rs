//! Every model of the paper's demo reads, and its triangle count agrees with a count made
//! another way: a plain line scan for OBJ, the header (binary) or `endfacet` lines (ASCII) for
//! STL, and ADMesh for the STL files where it is installed.

use crate::common;

use std::path::{Path, PathBuf};
use tabby::io::{Unit, obj, stl};
use tabby::mesh::Vec3;

fn paper_files(ext: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(common::paper(""))
        .expect("the shared paper folder")
        .map(|e| e.expect("a folder entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    files.sort();
    files
}

/// Triangles and distinct vertices an OBJ file's faces make, by a line scan: a face of n
/// corners gives n − 2 triangles.
fn scan_obj(text: &str) -> (usize, usize) {
    let vertices = text.lines().filter(|l| l.starts_with("v ")).count();
    let triangles = text
        .lines()
        .filter(|l| l.starts_with("f "))
        .map(|l| l.split_whitespace().count() - 1 - 2)
        .sum();
    (triangles, vertices)
}

#[test]
fn every_paper_obj_reads_with_its_face_count() {
    let files = paper_files("obj");
    assert!(files.len() >= 15, "expected the paper's OBJ models");
    for path in files {
        let bytes = std::fs::read(&path).unwrap();
        let text = String::from_utf8(bytes.clone()).unwrap();
        let model = obj::read(&bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(model.unit, Unit::Millimeter);
        let (triangles, vertices) = scan_obj(&text);
        let merged = model.merged();
        merged.sanity_check();
        assert_eq!(merged.triangles.len(), triangles, "{}", path.display());
        assert!(merged.positions.len() <= vertices, "{}", path.display());
        // Each vertex of an object is used by one of its triangles.
        for o in &model.objects {
            let mut used = vec![false; o.mesh.positions.len()];
            o.mesh
                .triangles
                .iter()
                .flatten()
                .for_each(|&v| used[v as usize] = true);
            assert!(used.iter().all(|&u| u), "{}: unused vertex", path.display());
        }
        assert!(merged.area() > 0.0, "{}", path.display());
    }
}

#[test]
fn named_groups_of_the_paper_obj_files_become_objects() {
    for (file, name) in [
        ("cone.obj", "cone"),
        ("cylinder.obj", "cylinder"),
        ("sphere.obj", "sphere"),
    ] {
        let model = obj::read(&std::fs::read(common::paper(file)).unwrap()).unwrap();
        let names: Vec<_> = model.objects.iter().map(|o| o.name.as_deref()).collect();
        assert_eq!(names, [Some(name)], "{file}");
    }
}

/// The triangle count an STL file states: the binary header's, or its `endfacet` lines.
fn stated_count(bytes: &[u8]) -> usize {
    if bytes.starts_with(b"solid") && !bytes.contains(&0) {
        let text = std::str::from_utf8(bytes).unwrap();
        text.lines().filter(|l| l.trim() == "endfacet").count()
    } else {
        u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize
    }
}

#[test]
fn paper_stl_files_read_with_their_stated_count() {
    for (file, ascii) in [("cup-1.stl", false), ("knight.stl", true)] {
        let path = common::paper(file);
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(bytes.starts_with(b"solid"), ascii, "{file}");
        let model = stl::read(&bytes).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!(model.objects.len(), 1);
        let mesh = &model.objects[0].mesh;
        mesh.sanity_check();
        assert_eq!(mesh.triangles.len(), stated_count(&bytes), "{file}");
        assert_eq!(mesh.positions.len(), 3 * mesh.triangles.len(), "{file}");
        if ascii {
            assert_eq!(model.objects[0].name.as_deref(), Some("exported"));
        }
        check_with_admesh(&path, mesh.triangles.len(), mesh.bounds());
    }
}

/// ADMesh's facet count and bounding box agree with ours.
fn check_with_admesh(path: &Path, triangles: usize, bounds: tabby::mesh::Aabb) {
    let Some(admesh) = common::program("admesh") else {
        return;
    };
    let out = std::process::Command::new(admesh)
        .arg(path)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let facets: usize = stdout
        .lines()
        .find(|l| l.starts_with("Number of facets"))
        .and_then(|l| l.split(':').nth(1)?.split_whitespace().next()?.parse().ok())
        .unwrap_or_else(|| panic!("no facet count in ADMesh's output:\n{stdout}"));
    assert_eq!(facets, triangles, "{}", path.display());
    let mut range = Vec::new();
    for axis in ["X", "Y", "Z"] {
        let line = stdout
            .lines()
            .find(|l| l.starts_with(&format!("Min {axis} =")))
            .unwrap_or_else(|| panic!("no {axis} range in ADMesh's output:\n{stdout}"));
        let values: Vec<f64> = line
            .split(['=', ','])
            .filter_map(|s| s.trim().parse().ok())
            .collect();
        range.push((values[0], values[1]));
    }
    let min = Vec3::new(range[0].0, range[1].0, range[2].0);
    let max = Vec3::new(range[0].1, range[1].1, range[2].1);
    let tolerance = 1e-5 * bounds.diagonal().max(1.0);
    assert!(
        (min - bounds.min).abs().max_element() < tolerance,
        "{min} vs {}",
        bounds.min
    );
    assert!(
        (max - bounds.max).abs().max_element() < tolerance,
        "{max} vs {}",
        bounds.max
    );
}

#[test]
fn paper_stl_files_survive_a_binary_round_trip() {
    for file in ["cup-1.stl", "knight.stl"] {
        let model = stl::read(&std::fs::read(common::paper(file)).unwrap()).unwrap();
        let mesh = &model.objects[0].mesh;
        let back = stl::read(&stl::write_binary(mesh, file)).unwrap();
        let back = &back.objects[0].mesh;
        assert_eq!(back.triangles, mesh.triangles);
        let scale = mesh.bounds().diagonal();
        for (a, b) in mesh.positions.iter().zip(&back.positions) {
            assert!((*a - *b).length() <= 1e-6 * scale, "{file}: {a} vs {b}");
        }
    }
}
