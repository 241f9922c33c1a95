use super::*;

const SQUARE: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

fn only_mesh(text: &str) -> Mesh {
    let model = read(text.as_bytes()).unwrap();
    assert_eq!(model.unit, Unit::Millimeter);
    assert_eq!(model.objects.len(), 1, "{:?}", model.objects);
    model.objects[0].mesh.sanity_check();
    model.objects.into_iter().next().unwrap().mesh
}

fn err(text: &str) -> ObjError {
    read(text.as_bytes()).unwrap_err()
}

#[test]
fn triangle_and_index_forms() {
    let mesh = only_mesh(&format!("{SQUARE}f 1 2/7 3//4\nf 1/1/1 3/2/2 4/3/3\n"));
    assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    assert_eq!(mesh.positions.len(), 4);
    assert_eq!(mesh.positions[2], Vec3::new(1.0, 1.0, 0.0));
}

#[test]
fn n_gons_are_fanned_from_the_first_corner_in_order() {
    let text = "v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 1 2 3 4 5\n";
    assert_eq!(
        only_mesh(text).triangles,
        vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]
    );
}

#[test]
fn negative_indices_count_back_from_the_latest_vertex() {
    let text = format!("{SQUARE}f -4 -3 -2\nv 5 5 5\nf -1 -5 -4\n");
    let mesh = only_mesh(&text);
    // File vertices 1, 2, 3 and 5 are used (4 is not), so 5 becomes the fourth.
    assert_eq!(mesh.triangles, vec![[0, 1, 2], [3, 0, 1]]);
    assert_eq!(mesh.positions[3], Vec3::splat(5.0));
}

#[test]
fn weight_and_colours_are_tolerated() {
    let text = "v 0 0 0 1\nv 1 0 0 0.5 0.2 0.3\nv 0 1 0 1 0.5 0.2 0.3\nf 1 2 3\n";
    let mesh = only_mesh(text);
    assert_eq!(mesh.positions[1], Vec3::new(1.0, 0.0, 0.0));
}

#[test]
fn numbers_in_any_float_syntax() {
    let mesh = only_mesh("v 1e3 -2.5E-1 +3\nv .5 5. -0\nv 1 0 0\nf 1 2 3\n");
    assert_eq!(mesh.positions[0], Vec3::new(1000.0, -0.25, 3.0));
    assert_eq!(mesh.positions[1], Vec3::new(0.5, 5.0, 0.0));
}

#[test]
fn ignored_statements_comments_crlf_and_continuations() {
    let text = "# a comment\r\nmtllib x.mtl\r\nvt 0 0\r\nvn 0 0 1\r\nvp 0.5\r\n\
        v 0 0 0 # trailing comment\r\nv 1 0 0\r\nv 1 1 0\r\nv 0 1 0\r\n\
        usemtl red\r\ns off\r\nl 1 2\r\np 1\r\nf 1 2 \\\r\n 3 \\\n4\r\n";
    let model = read(text.as_bytes()).unwrap();
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
    assert_eq!(model.objects[0].mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
}

#[test]
fn unknown_statements_warn_once() {
    let text = format!("{SQUARE}cstype bezier\ncstype bezier\nf 1 2 3\n");
    let model = read(text.as_bytes()).unwrap();
    assert_eq!(model.warnings.len(), 1);
    assert!(model.warnings[0].contains("line 5") && model.warnings[0].contains("cstype"));
}

#[test]
fn objects_hold_only_their_vertices_in_file_order() {
    let text = format!(
        "{SQUARE}v 9 9 9\nf 4 2 1\no first\nf 1 2 3\no second thing\nf 5 3 4\ng ignored\nf 1 3 4\n"
    );
    let model = read(text.as_bytes()).unwrap();
    let names: Vec<_> = model.objects.iter().map(|o| o.name.clone()).collect();
    assert_eq!(
        names,
        [None, Some("first".into()), Some("second thing".into())]
    );
    let unnamed = &model.objects[0].mesh;
    assert_eq!(unnamed.positions.len(), 3);
    assert_eq!(unnamed.triangles, vec![[2, 1, 0]]);
    let second = &model.objects[2].mesh;
    // Vertices 1, 3, 4 and 5 in file order; the `g` face stays in this object.
    assert_eq!(
        second.positions,
        vec![
            Vec3::ZERO,
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::splat(9.0)
        ]
    );
    assert_eq!(second.triangles, vec![[3, 1, 2], [0, 1, 2]]);
    for o in &model.objects {
        o.mesh.sanity_check();
    }
}

#[test]
fn groups_start_objects_when_there_is_no_o() {
    let text = format!("{SQUARE}g a\ng b\nf 1 2 3\ng\nf 1 3 4\n");
    let model = read(text.as_bytes()).unwrap();
    let names: Vec<_> = model.objects.iter().map(|o| o.name.clone()).collect();
    assert_eq!(names, [Some("b".into()), None]);
}

#[test]
fn invalid_utf8_gives_line_and_offset() {
    let mut bytes = format!("{SQUARE}f 1 2 3\n").into_bytes();
    bytes[9] = 0xc3;
    bytes[10] = b'(';
    assert_eq!(
        read(&bytes),
        Err(ObjError::InvalidUtf8 { line: 2, offset: 9 })
    );
}

#[test]
fn bad_number_gives_line_and_column() {
    assert_eq!(
        err("v 0 0 0\nv 1 0x1 0\n"),
        ObjError::BadNumber {
            line: 2,
            column: 5,
            text: "0x1".into()
        }
    );
}

#[test]
fn non_finite_coordinate_gives_line_and_column() {
    assert_eq!(
        err("v 0 0 0\nv 1  nan 0\n"),
        ObjError::NonFinite { line: 2, column: 6 }
    );
    assert_eq!(
        err("v inf 0 0\n"),
        ObjError::NonFinite { line: 1, column: 3 }
    );
}

#[test]
fn missing_coordinates_is_an_error() {
    assert_eq!(
        err("v 0 0 0\nv 1 2\n"),
        ObjError::MissingCoordinates { line: 2, found: 2 }
    );
}

#[test]
fn too_many_values_is_an_error() {
    assert_eq!(
        err("v 0 0 0 1 1 1 1 1\n"),
        ObjError::TooManyValues {
            line: 1,
            column: 17
        }
    );
}

#[test]
fn malformed_corner_is_an_error() {
    for corner in ["1/2/3/4", "a", "1/x", "/1", "1.5", "1//x"] {
        let text = format!("{SQUARE}f 1 2 {corner}\n");
        assert_eq!(
            err(&text),
            ObjError::BadIndex {
                line: 5,
                column: 7,
                text: corner.into()
            },
            "{corner}"
        );
    }
}

#[test]
fn index_zero_is_an_error() {
    assert_eq!(
        err(&format!("{SQUARE}f 1 0 2\n")),
        ObjError::IndexZero { line: 5, column: 5 }
    );
}

#[test]
fn index_out_of_range_is_an_error() {
    assert_eq!(
        err(&format!("{SQUARE}f 1 2 5\n")),
        ObjError::IndexOutOfRange {
            line: 5,
            column: 7,
            index: 5,
            defined: 4
        }
    );
    assert_eq!(
        err(&format!("{SQUARE}f 1 2 -5\n")),
        ObjError::IndexOutOfRange {
            line: 5,
            column: 7,
            index: -5,
            defined: 4
        }
    );
    // A vertex defined after the face does not count.
    assert!(matches!(
        err("v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n"),
        ObjError::IndexOutOfRange { index: 3, .. }
    ));
    assert!(matches!(
        err(&format!("{SQUARE}f 1 2 {}\n", i64::MIN)),
        ObjError::IndexOutOfRange { .. }
    ));
}

#[test]
fn face_too_small_is_an_error() {
    assert_eq!(
        err(&format!("{SQUARE}f 1 2\n")),
        ObjError::FaceTooSmall {
            line: 5,
            corners: 2
        }
    );
    assert_eq!(
        err(&format!("{SQUARE}f\n")),
        ObjError::FaceTooSmall {
            line: 5,
            corners: 0
        }
    );
}

#[test]
fn no_faces_is_an_error() {
    assert_eq!(err(SQUARE), ObjError::NoFaces);
    assert_eq!(err(""), ObjError::NoFaces);
}

#[test]
fn columns_count_characters_and_continued_lines_report_their_first_line() {
    assert_eq!(
        err("o é\nv 0 0 0\nv é 0 0\n"),
        ObjError::BadNumber {
            line: 3,
            column: 3,
            text: "é".into()
        }
    );
    assert_eq!(
        err(&format!("{SQUARE}f 1 \\\n2 \\\n 9\n")),
        ObjError::IndexOutOfRange {
            line: 5,
            column: 10,
            index: 9,
            defined: 4
        }
    );
}
