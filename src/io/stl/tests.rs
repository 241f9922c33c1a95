use super::*;
use crate::mesh::primitives;

/// A binary STL of `corners` (three per triangle), with `header` and the right count.
fn binary(header: &[u8], triangles: &[[[f32; 3]; 3]]) -> Vec<u8> {
    let mut out = header.to_vec();
    out.resize(80, b' ');
    out.extend_from_slice(&(triangles.len() as u32).to_le_bytes());
    for t in triangles {
        out.extend_from_slice(&[0u8; 12]);
        for c in t {
            for x in c {
                out.extend_from_slice(&x.to_le_bytes());
            }
        }
        out.extend_from_slice(&[0, 0]);
    }
    out
}

const TRI: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

const ONE_FACET: &str = "solid one\n\
    facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n \
    endloop\nendfacet\nendsolid one\n";

#[test]
fn binary_triangles_get_their_own_vertices() {
    let model = read(&binary(b"any header", &[TRI, TRI])).unwrap();
    assert_eq!(model.unit, Unit::Millimeter);
    assert_eq!(model.objects.len(), 1);
    let mesh = &model.objects[0].mesh;
    mesh.sanity_check();
    assert_eq!(mesh.triangles, vec![[0, 1, 2], [3, 4, 5]]);
    assert_eq!(mesh.positions[4], Vec3::new(1.0, 0.0, 0.0));
}

#[test]
fn binary_whose_header_begins_with_solid_is_read_as_binary() {
    let model = read(&binary(b"solid made by a CAD exporter", &[TRI])).unwrap();
    assert_eq!(model.objects[0].mesh.triangles.len(), 1);
    assert_eq!(model.objects[0].name, None);
}

#[test]
fn damaged_binary_beginning_with_solid_reports_the_count() {
    let mut bytes = binary(b"solid x", &[TRI, TRI]);
    bytes.truncate(bytes.len() - 7);
    let err = read(&bytes).unwrap_err();
    assert_eq!(
        err,
        StlError::CountMismatch {
            count: 2,
            expected: 184,
            len: 177
        }
    );
    assert!(err.to_string().contains("truncated"), "{err}");
}

#[test]
fn empty_binary_is_an_error() {
    assert_eq!(read(&binary(b"", &[])), Err(StlError::Empty));
}

#[test]
fn empty_ascii_is_an_error() {
    assert_eq!(read(b"solid x\nendsolid x\n"), Err(StlError::Empty));
}

#[test]
fn too_short_is_an_error() {
    assert_eq!(read(b"abc"), Err(StlError::TooShort { len: 3 }));
    assert_eq!(read(b""), Err(StlError::TooShort { len: 0 }));
}

#[test]
fn count_mismatch_states_both_numbers() {
    let mut bytes = binary(b"", &[TRI]);
    bytes.extend_from_slice(&[1, 2, 3]);
    let err = read(&bytes).unwrap_err();
    assert_eq!(
        err,
        StlError::CountMismatch {
            count: 1,
            expected: 134,
            len: 137
        }
    );
    let text = err.to_string();
    assert!(text.contains("134") && text.contains("137"), "{text}");
    assert!(text.contains("trailing"), "{text}");
}

#[test]
fn huge_count_is_rejected_without_allocating() {
    let mut bytes = binary(b"", &[TRI]);
    bytes[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(matches!(
        read(&bytes),
        Err(StlError::CountMismatch {
            count: u32::MAX,
            ..
        })
    ));
}

#[test]
fn non_finite_binary_vertex_names_triangle_and_corner() {
    let mut bad = TRI;
    bad[2][1] = f32::NAN;
    let err = read(&binary(b"", &[TRI, bad])).unwrap_err();
    assert!(
        matches!(
            err,
            StlError::NonFiniteVertex {
                triangle: 1,
                corner: 2,
                ..
            }
        ),
        "{err:?}"
    );
    bad[2][1] = f32::INFINITY;
    assert!(matches!(
        read(&binary(b"", &[bad])),
        Err(StlError::NonFiniteVertex {
            triangle: 0,
            corner: 2,
            ..
        })
    ));
}

#[test]
fn ascii_solid_name_and_corners() {
    let model = read(ONE_FACET.as_bytes()).unwrap();
    assert_eq!(model.objects.len(), 1);
    assert_eq!(model.objects[0].name.as_deref(), Some("one"));
    let mesh = &model.objects[0].mesh;
    mesh.sanity_check();
    assert_eq!(mesh.triangles, vec![[0, 1, 2]]);
    assert_eq!(mesh.positions[2], Vec3::new(0.0, 1.0, 0.0));
}

#[test]
fn ascii_numbers_in_any_float_syntax_and_keywords_in_any_case() {
    let text = "  SOLID\r\nFACET NORMAL 0 0 0\r\nOUTER LOOP\r\nVERTEX 1e3 -2.5E-1 +3\r\n\
        vertex .5 5. -0\r\nvertex 1.25e+2 0 7\r\nENDLOOP\r\nENDFACET\r\nENDSOLID\r\n";
    let model = read(text.as_bytes()).unwrap();
    assert_eq!(model.objects[0].name, None);
    let p = &model.objects[0].mesh.positions;
    assert_eq!(p[0], Vec3::new(1000.0, -0.25, 3.0));
    assert_eq!(p[1], Vec3::new(0.5, 5.0, 0.0));
    assert_eq!(p[2], Vec3::new(125.0, 0.0, 7.0));
}

#[test]
fn ascii_normal_is_ignored() {
    let text = ONE_FACET.replace("normal 0 0 1", "normal nan 7 -inf");
    assert!(read(text.as_bytes()).is_ok());
}

#[test]
fn ascii_several_solids_become_several_objects() {
    let two = format!("{ONE_FACET}{}", ONE_FACET.replace("one", "two words"));
    let model = read(two.as_bytes()).unwrap();
    let names: Vec<_> = model.objects.iter().map(|o| o.name.clone()).collect();
    assert_eq!(names, [Some("one".into()), Some("two words".into())]);
    assert_eq!(model.objects[1].mesh.triangles, vec![[0, 1, 2]]);
}

#[test]
fn ascii_empty_solid_among_others_is_dropped_with_a_warning() {
    let text = format!("solid nothing\nendsolid\n{ONE_FACET}");
    let model = read(text.as_bytes()).unwrap();
    assert_eq!(model.objects.len(), 1);
    assert_eq!(model.warnings.len(), 1);
    assert!(model.warnings[0].contains("nothing"));
}

#[test]
fn ascii_invalid_utf8_gives_the_byte_offset() {
    let mut bytes = ONE_FACET.as_bytes().to_vec();
    bytes[12] = 0xff;
    assert_eq!(read(&bytes), Err(StlError::InvalidUtf8 { offset: 12 }));
}

#[test]
fn ascii_unexpected_word_gives_line_and_column() {
    let text = ONE_FACET.replace("  vertex 0 1 0\n", "");
    assert_eq!(
        read(text.as_bytes()),
        Err(StlError::Unexpected {
            line: 6,
            column: 2,
            expected: "`vertex`",
            found: "endloop".into()
        })
    );
    let text = format!("{ONE_FACET}garbage");
    assert!(matches!(
        read(text.as_bytes()),
        Err(StlError::Unexpected {
            line: 10,
            column: 1,
            expected: "`solid`",
            ..
        })
    ));
}

#[test]
fn ascii_unexpected_end_gives_where_the_file_ends() {
    let text = "solid x\nfacet normal 0 0 1\n outer loop\n  vertex 0 0";
    assert_eq!(
        read(text.as_bytes()),
        Err(StlError::UnexpectedEnd {
            line: 4,
            column: 13,
            expected: "a number"
        })
    );
    let text = ONE_FACET.replace("endsolid one\n", "");
    assert!(matches!(
        read(text.as_bytes()),
        Err(StlError::UnexpectedEnd {
            expected: "`facet` or `endsolid`",
            ..
        })
    ));
}

#[test]
fn ascii_bad_number_gives_line_and_column() {
    let text = ONE_FACET.replace("vertex 1 0 0", "vertex 1 0.0.1 0");
    assert_eq!(
        read(text.as_bytes()),
        Err(StlError::BadNumber {
            line: 5,
            column: 12,
            text: "0.0.1".into()
        })
    );
}

#[test]
fn ascii_non_finite_vertex_gives_line_triangle_and_corner() {
    let text = format!(
        "{ONE_FACET}{}",
        ONE_FACET.replace("vertex 1 0 0", "vertex 1 inf 0")
    );
    assert_eq!(
        read(text.as_bytes()),
        Err(StlError::NonFiniteNumber {
            line: 14,
            column: 12,
            triangle: 1,
            corner: 1
        })
    );
}

#[test]
fn error_quotes_are_cut() {
    let long = "x".repeat(100);
    let text = format!("solid a\n{long}\n");
    let Err(StlError::Unexpected { found, .. }) = read(text.as_bytes()) else {
        panic!("expected an Unexpected error");
    };
    assert_eq!(found.chars().count(), QUOTE_LEN + 1);
}

#[test]
fn write_binary_round_trips() {
    let cube = primitives::cube(2.5).transformed(|p| p + Vec3::new(0.1, -3.0, 7.0), false);
    let bytes = write_binary(&cube, "tabby round trip");
    assert_eq!(bytes.len(), 84 + 50 * cube.triangles.len());
    assert!(bytes.starts_with(b"tabby round trip\0"));
    let model = read(&bytes).unwrap();
    let back = &model.objects[0].mesh;
    assert_eq!(back.triangles.len(), cube.triangles.len());
    for t in 0..cube.triangles.len() {
        for (a, b) in cube.corners(t).iter().zip(back.corners(t)) {
            assert!((*a - b).abs().max_element() < 1e-5, "{a} vs {b}");
        }
        // The stored normal is the geometric one.
        let at = 84 + 50 * t;
        let n: Vec<f32> = bytes[at..at + 12]
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        let expected = cube.face_cross(t).normalize();
        assert!((Vec3::new(n[0].into(), n[1].into(), n[2].into()) - expected).length() < 1e-6);
    }
    assert!((back.signed_volume() - cube.signed_volume()).abs() < 1e-4);
}

#[test]
fn write_binary_cuts_a_long_header_at_a_character_boundary() {
    let header = "é".repeat(60); // 120 bytes
    let bytes = write_binary(&primitives::cube(1.0), &header);
    assert_eq!(&bytes[..80], "é".repeat(40).as_bytes());
    let bytes = write_binary(&primitives::cube(1.0), &format!("x{header}"));
    assert_eq!(bytes[79], 0);
}

#[test]
fn write_binary_coordinates_beyond_f32_are_refused_on_reading() {
    let far = primitives::cube(1.0).transformed(|p| p * 1e300, false);
    assert!(matches!(
        read(&write_binary(&far, "")),
        Err(StlError::NonFiniteVertex { triangle: 0, .. })
    ));
}
