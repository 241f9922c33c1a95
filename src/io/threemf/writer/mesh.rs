//! The `<mesh>` element as bytes, formatted in parallel.
//!
//! Vertices and triangles are cut into runs of [`CHUNK`] lines; each run is formatted on its
//! own (with rayon) into a byte buffer, and the buffers are handed on in order. The cut points
//! depend only on the mesh, so the bytes are the same whatever the number of threads.
//!
//! Numbers: indices with `itoa`; coordinates with the shortest decimal digits that read back
//! to the same `f64` (`zmij`, the Schubfach/yy algorithm), laid out as Rust's `Display` lays
//! them out: never an exponent, no trailing `.0`, `-0` written `0`. The digits are
//! `Display`'s except in an exact tie between two shortest candidates (e.g.
//! 1658206780088562.25, written `…562.2` where `Display` writes `…562.3`): both read back
//! to the same double. A unit test checks this on a million random doubles.
//!
//! Complexity: linear in the mesh size; memory: two batches of formatted text (a few MB),
//! not the whole element.

use crate::mesh::Mesh;
use rayon::prelude::*;
use std::convert::Infallible;

/// Lines per formatting task. Fixed, so that output never depends on the thread count.
pub const CHUNK: usize = 1 << 14;
/// Formatting tasks per batch: a batch is formatted (in parallel) while the one before it is
/// handed to the sink, so that formatting overlaps with compressing.
const BATCH: usize = 8;

/// One formatting task.
#[derive(Clone, Copy)]
enum Task {
    Head,
    Vertices(usize),
    Middle,
    Triangles(usize),
    Tail,
}

/// Hands `<mesh>…</mesh>` for `mesh` to `sink` piece by piece, in order: coordinates
/// multiplied by `scale`, each line after the first indented by `indent`, no newline after
/// the closing tag. Pieces are formatted in parallel a batch at a time, the next batch while
/// `sink` takes the current one; memory stays at two batches.
///
/// # Errors
/// The first error `sink` returns.
pub fn write_mesh<E: Send>(
    mesh: &Mesh,
    scale: f64,
    indent: &str,
    sink: &mut (impl FnMut(&[u8]) -> Result<(), E> + Send),
) -> Result<(), E> {
    let mut tasks = vec![Task::Head];
    tasks.extend((0..mesh.positions.len().div_ceil(CHUNK)).map(Task::Vertices));
    tasks.push(Task::Middle);
    tasks.extend((0..mesh.triangles.len().div_ceil(CHUNK)).map(Task::Triangles));
    tasks.push(Task::Tail);
    let format_batch = |batch: &[Task]| -> Vec<Vec<u8>> {
        batch
            .par_iter()
            .map(|&t| format_task(mesh, scale, indent.as_bytes(), t))
            .collect()
    };
    let mut batches = tasks.chunks(BATCH);
    let mut current = batches.next().map(format_batch).unwrap_or_default();
    loop {
        let next = batches.next();
        let (written, formatted) = rayon::join(
            || current.iter().try_for_each(|piece| sink(piece)),
            || next.map(format_batch),
        );
        written?;
        match formatted {
            Some(f) => current = f,
            None => return Ok(()),
        }
    }
}

/// The text of one task.
fn format_task(mesh: &Mesh, scale: f64, ind: &[u8], task: Task) -> Vec<u8> {
    match task {
        Task::Head => [b"<mesh>\n", ind, b" <vertices>\n"].concat(),
        Task::Middle => [ind, b" </vertices>\n", ind, b" <triangles>\n"].concat(),
        Task::Tail => [ind, b" </triangles>\n", ind, b"</mesh>"].concat(),
        Task::Vertices(i) => {
            let chunk = &mesh.positions[i * CHUNK..((i + 1) * CHUNK).min(mesh.positions.len())];
            let mut out = Vec::with_capacity(chunk.len() * (ind.len() + 64));
            push_vertices(&mut out, chunk, scale, ind);
            out
        }
        Task::Triangles(i) => {
            let chunk = &mesh.triangles[i * CHUNK..((i + 1) * CHUNK).min(mesh.triangles.len())];
            let mut out = Vec::with_capacity(chunk.len() * (ind.len() + 48));
            push_triangles(&mut out, chunk, 0, ind);
            out
        }
    }
}

/// Appends one `<vertex>` line per position (multiplied by `scale`), each indented by `ind`
/// and two spaces.
pub fn push_vertices(out: &mut Vec<u8>, positions: &[crate::mesh::Vec3], scale: f64, ind: &[u8]) {
    let mut floats = zmij::Buffer::new();
    for p in positions {
        out.extend_from_slice(ind);
        out.extend_from_slice(b"  <vertex x=\"");
        push_f64(out, &mut floats, p.x * scale);
        out.extend_from_slice(b"\" y=\"");
        push_f64(out, &mut floats, p.y * scale);
        out.extend_from_slice(b"\" z=\"");
        push_f64(out, &mut floats, p.z * scale);
        out.extend_from_slice(b"\"/>\n");
    }
}

/// Appends one `<triangle>` line per triangle, its indices raised by `offset`, each indented
/// by `ind` and two spaces.
pub fn push_triangles(out: &mut Vec<u8>, triangles: &[[u32; 3]], offset: u32, ind: &[u8]) {
    push_triangles_with(out, triangles, offset, ind, |_| None);
}

/// As [`push_triangles`], with `extra(i)` (attributes, each with its leading space) written
/// into the element of triangle `i` where it gives some.
pub fn push_triangles_with<'a>(
    out: &mut Vec<u8>,
    triangles: &[[u32; 3]],
    offset: u32,
    ind: &[u8],
    extra: impl Fn(usize) -> Option<&'a str>,
) {
    let mut ints = itoa::Buffer::new();
    for (i, &[a, b, c]) in triangles.iter().enumerate() {
        out.extend_from_slice(ind);
        out.extend_from_slice(b"  <triangle v1=\"");
        out.extend_from_slice(ints.format(a + offset).as_bytes());
        out.extend_from_slice(b"\" v2=\"");
        out.extend_from_slice(ints.format(b + offset).as_bytes());
        out.extend_from_slice(b"\" v3=\"");
        out.extend_from_slice(ints.format(c + offset).as_bytes());
        out.push(b'"');
        if let Some(extra) = extra(i) {
            out.extend_from_slice(extra.as_bytes());
        }
        out.extend_from_slice(b"/>\n");
    }
}

/// `<mesh>…</mesh>` around the `<vertex>` lines `vertices` and the `<triangle>` lines
/// `triangles`, indented by `ind`.
pub fn mesh_element(ind: &[u8], vertices: &[u8], triangles: &[u8]) -> Vec<u8> {
    [
        b"<mesh>\n",
        ind,
        b" <vertices>\n",
        vertices,
        ind,
        b" </vertices>\n",
        ind,
        b" <triangles>\n",
        triangles,
        ind,
        b" </triangles>\n",
        ind,
        b"</mesh>",
    ]
    .concat()
}

/// `<mesh>…</mesh>` for `mesh` as one buffer (see [`write_mesh`]).
pub fn mesh_bytes(mesh: &Mesh, scale: f64, indent: &str) -> Vec<u8> {
    let mut out = Vec::new();
    let _ = write_mesh(mesh, scale, indent, &mut |piece: &[u8]| {
        out.extend_from_slice(piece);
        Ok::<(), Infallible>(())
    });
    out
}

/// Appends finite `v` as `Display` writes it, except that `-0` is written `0`.
pub fn push_f64(out: &mut Vec<u8>, buf: &mut zmij::Buffer, v: f64) {
    if v == 0.0 {
        out.push(b'0');
        return;
    }
    let s = buf.format_finite(v).as_bytes();
    match s.iter().position(|&b| b == b'e') {
        None => out.extend_from_slice(s.strip_suffix(b".0").unwrap_or(s)),
        Some(e) => push_plain(out, &s[..e], &s[e + 1..]),
    }
}

/// Appends `mantissa`×10^`exponent` (`-1.25`, `+33`) in plain decimal notation.
fn push_plain(out: &mut Vec<u8>, mantissa: &[u8], exponent: &[u8]) {
    let (negative, mantissa) = match mantissa.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, mantissa),
    };
    let digits: Vec<u8> = mantissa.iter().copied().filter(|&b| b != b'.').collect();
    let int_digits = mantissa
        .iter()
        .position(|&b| b == b'.')
        .unwrap_or(mantissa.len()) as i64;
    let exp = parse_exponent(exponent);
    // The number of digits before the decimal point.
    let point = int_digits + exp;
    if negative {
        out.push(b'-');
    }
    let n = digits.len() as i64;
    if point >= n {
        out.extend_from_slice(&digits);
        out.resize(out.len() + (point - n) as usize, b'0');
    } else if point <= 0 {
        out.extend_from_slice(b"0.");
        out.resize(out.len() + (-point) as usize, b'0');
        out.extend_from_slice(&digits);
    } else {
        out.extend_from_slice(&digits[..point as usize]);
        out.push(b'.');
        out.extend_from_slice(&digits[point as usize..]);
    }
}

/// `+33`, `-27` or `5` as a number.
fn parse_exponent(s: &[u8]) -> i64 {
    let (sign, digits) = match s.split_first() {
        Some((b'-', rest)) => (-1, rest),
        Some((b'+', rest)) => (1, rest),
        _ => (1, s),
    };
    sign * digits
        .iter()
        .fold(0i64, |acc, &d| acc * 10 + i64::from(d.wrapping_sub(b'0')))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn formatted(v: f64) -> String {
        let mut out = Vec::new();
        push_f64(&mut out, &mut zmij::Buffer::new(), v);
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn floats_are_written_as_display_writes_them() {
        let special = [
            1.0,
            -1.0,
            10.0,
            0.1,
            1e-7,
            1.5e-5,
            123456789012345680.0,
            1e15,
            1e16,
            1e21,
            1e22,
            1e300,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            -2.5e-310,
            0.3,
            2.0f64.powi(60),
            100.0 / 3.0,
        ];
        for v in special {
            assert_eq!(formatted(v), format!("{v}"), "{v:e}");
        }
        // An exact tie between two shortest candidates: either reads back.
        let tie = 1658206780088562.0 + 0.25;
        assert_eq!(formatted(tie), "1658206780088562.2");
        assert_eq!(format!("{tie}"), "1658206780088562.3");
        assert_eq!(formatted(-0.0), "0");
        // Random bit patterns (xorshift), finite ones only, across the whole range.
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let (mut checked, mut ties) = (0, 0);
        while checked < 1_000_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let v = f64::from_bits(state);
            if !v.is_finite() || v == 0.0 {
                continue;
            }
            // And values of the size meshes have.
            let w = (v.to_bits() >> 11) as f64 / (1u64 << 53) as f64 * 400.0 - 200.0;
            for x in [v, w] {
                if x == 0.0 {
                    continue;
                }
                let (ours, display) = (formatted(x), format!("{x}"));
                if ours != display {
                    // Only in an exact tie: the exact value is `ours` with a 5 appended, and
                    // `Display` rounded the other way.
                    let exact = format!("{x:.1100}");
                    let exact = exact.trim_end_matches('0');
                    assert!(
                        exact.len() == ours.len() + 1
                            && exact.ends_with('5')
                            && exact.starts_with(&ours[..ours.len() - 1])
                            && ours.len() == display.len()
                            && display.parse::<f64>() == Ok(x)
                            && ours.parse::<f64>() == Ok(x),
                        "{x:e}: {ours} against {display}"
                    );
                    ties += 1;
                }
            }
            checked += 1;
        }
        assert!(ties < checked / 1000, "{ties} ties");
    }

    #[test]
    fn pieces_concatenate_to_the_element() {
        let mesh = crate::mesh::primitives::cube(2.0);
        let text = mesh_bytes(&mesh, 0.5, "  ");
        let text = String::from_utf8(text).unwrap();
        assert!(text.starts_with("<mesh>\n   <vertices>\n    <vertex x=\"0\" y=\"0\" z=\"0\"/>\n"));
        assert!(text.contains("    <vertex x=\"1\" y=\"1\" z=\"1\"/>\n"));
        assert!(text.ends_with("   </triangles>\n  </mesh>"));
        assert_eq!(text.matches("<triangle ").count(), 12);
    }
}
