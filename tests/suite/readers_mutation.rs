//! Mutation tests for every reader: the shared STL, OBJ and 3MF files with bytes flipped,
//! inserted, deleted and cut, a few hundred cases per file. A reader may return an error, but
//! must never panic, and what it returns must hold the mesh invariants.
//!
//! The cases are deterministic (a fixed-seed xorshift generator), so a failure reproduces; the
//! message names the file, the case and the mutations. For 3MF, most byte mutations of the zip
//! only reach the CRC check, so the model part is also mutated after decompression and the
//! package re-zipped in memory.

use crate::common;

use std::io::{Cursor, Read, Write};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use tabby::io::{Model, obj, stl, threemf};

/// Cases per file (halved for files over 256 KiB to bound the time).
const CASES: usize = 300;

/// Text that readers give meaning to, spliced in by the mutations.
const TOKENS: &[&[u8]] = &[
    b"solid",
    b"endsolid",
    b"facet normal",
    b"outer loop",
    b"vertex",
    b"endloop",
    b"endfacet",
    b"v ",
    b"f ",
    b"o ",
    b"g ",
    b"/",
    b"//",
    b"-1",
    b"0",
    b"\\\n",
    b"#",
    b"nan",
    b"inf",
    b"1e39",
    b"-1e308",
    b"\n",
    b"\r\n",
    b"\xff",
    b"\xc3",
    b"\0",
    b"<",
    b">",
    b"\"",
    b"&amp;",
    b"<vertex x=\"1\" y=\"2\" z=\"3\"/>",
    b"<triangle v1=\"0\" v2=\"1\" v3=\"9\"/>",
];

/// xorshift64*: small, deterministic, good enough to pick mutations.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// A number in `0..n` (`n > 0`).
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// Applies one to three random mutations to `bytes`, saying which.
fn mutate(bytes: &[u8], rng: &mut Rng) -> (Vec<u8>, String) {
    let mut out = bytes.to_vec();
    let mut what = Vec::new();
    for _ in 0..1 + rng.below(3) {
        let at = rng.below(out.len() + 1);
        match rng.below(6) {
            0 if at < out.len() => {
                let bit = 1u8 << rng.below(8);
                out[at] ^= bit;
                what.push(format!("flip {bit:#x} at {at}"));
            }
            1 => {
                let b = rng.next() as u8;
                out.insert(at, b);
                what.push(format!("insert {b:#x} at {at}"));
            }
            2 => {
                let token = TOKENS[rng.below(TOKENS.len())];
                out.splice(at..at, token.iter().copied());
                what.push(format!(
                    "insert {:?} at {at}",
                    String::from_utf8_lossy(token)
                ));
            }
            3 => {
                let end = (at + 1 + rng.below(64)).min(out.len());
                if at < end {
                    out.drain(at..end);
                    what.push(format!("delete {at}..{end}"));
                }
            }
            4 => {
                out.truncate(at);
                what.push(format!("truncate to {at}"));
            }
            _ => {
                let end = (at + 1 + rng.below(64)).min(out.len());
                let copy = out[at.min(end)..end].to_vec();
                let to = rng.below(out.len() + 1);
                out.splice(to..to, copy);
                what.push(format!("copy {at}..{end} to {to}"));
            }
        }
    }
    (out, what.join(", "))
}

fn check_model(model: &Model) {
    for object in &model.objects {
        object.mesh.sanity_check();
    }
}

/// How many mutated inputs a reader accepted and refused.
#[derive(Default)]
struct Tally {
    accepted: usize,
    refused: usize,
}

/// Runs `read` (which says whether it accepted the input) on mutations of `bytes`; panics
/// naming the case if the reader panics.
fn fuzz_file(name: &str, bytes: &[u8], seed: u64, read: &dyn Fn(&[u8]) -> bool, tally: &mut Tally) {
    let cases = if bytes.len() > 256 * 1024 {
        CASES / 2
    } else {
        CASES
    };
    let mut rng = Rng(seed | 1);
    for case in 0..cases {
        let (input, what) = mutate(bytes, &mut rng);
        match catch_unwind(AssertUnwindSafe(|| read(&input))) {
            Ok(true) => tally.accepted += 1,
            Ok(false) => tally.refused += 1,
            Err(_) => panic!("{name}: case {case} panicked ({what})"),
        }
    }
}

fn files(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    files.sort();
    files
}

fn name(path: &Path) -> String {
    path.file_name().unwrap().to_string_lossy().into_owned()
}

#[test]
fn mutated_stl_files_never_panic() {
    let stls = files(&common::paper(""), "stl");
    assert!(!stls.is_empty());
    let mut tally = Tally::default();
    for (i, path) in stls.iter().enumerate() {
        let bytes = std::fs::read(path).unwrap();
        let read = |b: &[u8]| stl::read(b).map(|m| check_model(&m)).is_ok();
        fuzz_file(&name(path), &bytes, 0x5717 + i as u64, &read, &mut tally);
    }
    // The mutations reach both the accepting and the refusing paths.
    assert!(
        tally.accepted > 0 && tally.refused > 0,
        "{} / {}",
        tally.accepted,
        tally.refused
    );
}

#[test]
fn mutated_obj_files_never_panic() {
    let objs = files(&common::paper(""), "obj");
    assert!(!objs.is_empty());
    let mut tally = Tally::default();
    for (i, path) in objs.iter().enumerate() {
        let bytes = std::fs::read(path).unwrap();
        let read = |b: &[u8]| obj::read(b).map(|m| check_model(&m)).is_ok();
        fuzz_file(&name(path), &bytes, 0x0b1 + i as u64, &read, &mut tally);
    }
    assert!(
        tally.accepted > 0 && tally.refused > 0,
        "{} / {}",
        tally.accepted,
        tally.refused
    );
}

fn read_3mf(bytes: &[u8]) -> bool {
    threemf::read(bytes)
        .map(|package| check_model(&package.to_model()))
        .is_ok()
}

/// The entries of a zip, in order, decompressed.
fn unzip(bytes: &[u8]) -> Vec<(String, Vec<u8>)> {
    let mut archive = zip::ZipArchive::new(Cursor::new(bytes)).expect("a sample 3MF is a zip");
    (0..archive.len())
        .map(|i| {
            let mut entry = archive.by_index(i).unwrap();
            let mut data = Vec::new();
            entry.read_to_end(&mut data).unwrap();
            (
                entry.name().expect("a sample entry name").into_owned(),
                data,
            )
        })
        .collect()
}

/// A zip of `entries`, stored uncompressed (which 3MF allows, and which keeps the test fast).
fn rezip(entries: &[(String, Vec<u8>)]) -> Vec<u8> {
    let mut writer = zip::ZipWriter::new(Cursor::new(Vec::new()));
    let options =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    for (name, data) in entries {
        writer.start_file(name.as_str(), options).unwrap();
        writer.write_all(data).unwrap();
    }
    writer.finish().unwrap().into_inner()
}

fn sample_3mfs() -> Vec<PathBuf> {
    let samples = common::shared_data().join("3mf-samples");
    let mut all = files(&samples.join("core"), "3mf");
    all.extend(files(&samples.join("mustpass"), "3mf"));
    all.extend(
        files(&samples.join("mustfail"), "3mf")
            .into_iter()
            .step_by(4),
    );
    assert!(!all.is_empty());
    all
}

#[test]
fn mutated_3mf_packages_never_panic() {
    // Until the 3MF reader accepts packages, every case is refused: no tally is asserted.
    let mut tally = Tally::default();
    for (i, path) in sample_3mfs().iter().enumerate() {
        let bytes = std::fs::read(path).unwrap();
        fuzz_file(&name(path), &bytes, 0x3af + i as u64, &read_3mf, &mut tally);
    }
}

#[test]
fn threemf_packages_with_mutated_model_xml_never_panic() {
    for (i, path) in sample_3mfs().iter().enumerate() {
        let entries = unzip(&std::fs::read(path).unwrap());
        let models: Vec<usize> = (0..entries.len())
            .filter(|&k| entries[k].0.ends_with(".model"))
            .collect();
        assert!(!models.is_empty(), "{}: no model part", name(path));
        let mut rng = Rng(0x3f0 + i as u64);
        let cases = CASES / 3;
        for case in 0..cases {
            let target = models[rng.below(models.len())];
            let (xml, what) = mutate(&entries[target].1, &mut rng);
            let mut mutated = entries.clone();
            mutated[target].1 = xml;
            let package = rezip(&mutated);
            let result = catch_unwind(AssertUnwindSafe(|| read_3mf(&package)));
            assert!(
                result.is_ok(),
                "{}: case {case} panicked ({} {what})",
                name(path),
                entries[target].0
            );
        }
    }
}
