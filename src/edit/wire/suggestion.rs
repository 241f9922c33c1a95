//! The binary form of a suggestion that `POST /suggest?wire` answers with: the small part as
//! JSON, the large part (the region's faces, every unit's outline on the surface) as typed
//! arrays the page views without parsing, and a region's faces only when the page does not
//! hold them already.
//!
//! A 100k-triangle model's lattice of 200 units is about 2 MB as the JSON of `POST /suggest`
//! (every outline point three decimal numbers, the region's faces a list of numbers); here
//! the outlines are 12 bytes a point and the region is left out while it stays the same.
//!
//! Every number is little-endian. The buffer:
//!
//! | bytes | what |
//! | --- | --- |
//! | 8 | the magic `TABBYSUG` |
//! | 4 | the format's version, `u32` 1 |
//! | 4 | the JSON's length `j` in bytes, `u32` |
//! | `j`, padded with spaces to a multiple of 4 | the head, UTF-8 JSON (below) |
//! | the rest | the data: sections of `u32` face indices and `f32` x, y, z points |
//!
//! The head is [`LiveSuggestion`] as `POST /suggest` writes it, but each texture is
//! `{object, region, units, outline}`: `region` is `null` (an earlier texture on the object
//! changed its mesh) or `{digest, faces}`, where `digest` names the face list and `faces` is
//! the section of its face indices, or `null` when the request's `have` named that digest;
//! each unit is `{center, normal, demonstrated, dropped, pieces}`, `pieces` the point counts of
//! its outline's pieces; `outline` is the section of every unit's pieces' points, in order. A
//! section is `{offset, count}`: its byte offset from the start of the data, and how many
//! items (faces, or points) it holds. Every section starts on a multiple of 4 bytes.
//!
//! # Complexity
//! O(r + p) for a region of r faces (when sent, and to digest it) and p outline points.

use super::{WireError, word};
use crate::pipeline::session::{LiveStages, LiveSuggestion};
use crate::pipeline::suggest::SuggestReport;
use serde::Serialize;
use std::hash::{Hash, Hasher};

/// The format's magic.
pub const MAGIC: &[u8; 8] = b"TABBYSUG";
/// The format's version.
pub const VERSION: u32 = 1;

/// A stretch of the data.
#[derive(Serialize)]
struct Section {
    offset: usize,
    count: usize,
}

#[derive(Serialize)]
struct Head<'a> {
    report: &'a SuggestReport,
    geometry: bool,
    hints_per_model_unit: f64,
    charts_reused: usize,
    charts_made: usize,
    regions_reused: usize,
    units_kept: usize,
    units_laid: usize,
    stages: &'a LiveStages,
    seconds: f64,
    textures: Vec<TextureHead>,
}

#[derive(Serialize)]
struct TextureHead {
    object: usize,
    region: Option<RegionHead>,
    units: Vec<UnitHead>,
    outline: Section,
}

#[derive(Serialize)]
struct RegionHead {
    digest: String,
    faces: Option<Section>,
}

#[derive(Serialize)]
struct UnitHead {
    center: [f64; 3],
    normal: [f64; 3],
    demonstrated: Option<usize>,
    dropped: bool,
    pieces: Vec<usize>,
}

/// The name of a region's face list: a 64-bit hash of the faces, in hexadecimal.
pub fn digest(faces: &[u32]) -> String {
    let mut hasher = std::hash::DefaultHasher::new();
    faces.hash(&mut hasher);
    format!("{:016x}", hasher.finish())
}

/// `live` in the binary form above; a region whose digest is in `have` is named, not sent.
///
/// # Errors
/// [`WireError::TooLarge`] when the head's JSON is longer than a `u32` counts.
pub fn encode(live: &LiveSuggestion, have: &[&str]) -> Result<Vec<u8>, WireError> {
    let mut data: Vec<u8> = Vec::new();
    let textures = (live.textures.iter())
        .map(|t| {
            let region = t.region_faces.as_ref().map(|faces| {
                let digest = digest(faces);
                let faces = (!have.contains(&digest.as_str())).then(|| {
                    let offset = data.len();
                    for f in faces {
                        data.extend_from_slice(&f.to_le_bytes());
                    }
                    Section {
                        offset,
                        count: faces.len(),
                    }
                });
                RegionHead { digest, faces }
            });
            let offset = data.len();
            let mut count = 0;
            let units = (t.units.iter())
                .map(|u| {
                    for p in u.outline.iter().flatten() {
                        for x in p {
                            data.extend_from_slice(&(*x as f32).to_le_bytes());
                        }
                    }
                    count += u.outline.iter().map(Vec::len).sum::<usize>();
                    UnitHead {
                        center: u.center,
                        normal: u.normal,
                        demonstrated: u.demonstrated,
                        dropped: u.dropped,
                        pieces: u.outline.iter().map(Vec::len).collect(),
                    }
                })
                .collect();
            TextureHead {
                object: t.object,
                region,
                units,
                outline: Section { offset, count },
            }
        })
        .collect();
    let head = Head {
        report: &live.report,
        geometry: live.geometry,
        hints_per_model_unit: live.hints_per_model_unit,
        charts_reused: live.charts_reused,
        charts_made: live.charts_made,
        regions_reused: live.regions_reused,
        units_kept: live.units_kept,
        units_laid: live.units_laid,
        stages: &live.stages,
        seconds: live.seconds,
        textures,
    };
    let mut json = serde_json::to_vec(&head).expect("suggestions serialize");
    let length = word(json.len(), || "the suggestion's head in bytes".into())?;
    json.resize(json.len().next_multiple_of(4), b' ');
    let mut out = Vec::with_capacity(16 + json.len() + data.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&length);
    out.extend_from_slice(&json);
    out.extend_from_slice(&data);
    Ok(out)
}
