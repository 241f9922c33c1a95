//! An editing session: one model kept loaded between suggestions, for `tabby edit`.
//!
//! The editor asks "what would `apply` do with these hints?" after every edit of the
//! demonstration. [`Session::suggest`] answers with the same stages as `tabby suggest` and
//! `tabby apply` (`pipeline::plan`, `pipeline::stage::make`, through `pipeline::each_texture`),
//! but re-runs only the stages whose inputs changed (DESIGN.md, "The editor"):
//!
//! 1. **Once per session** ([`Session::open`]): the model file is read and every object welded
//!    (what [`Session::objects`] shows).
//! 2. **Once per textured object**, at the first suggestion that names it: the object is
//!    validated as a solid (the self-intersection search is the slowest check), and its BVH
//!    and adjacency are built.
//! 3. **Once per region**: a region's chart is kept in a [`ChartCache`], keyed by the
//!    region's faces and the first demonstrated point (which places the chart's cut); adding
//!    or moving a later unit, or changing the shape, kind, depth or pattern, reuses it.
//! 4. **Every suggestion**: the hints are parsed, the demonstration projected, the region
//!    selected, the pattern inferred, and (with [`Detail::Geometry`]) the geometry made once
//!    as `apply` makes it, to learn which units it would drop. Every unit's centre, normal and
//!    outline are lifted from the chart to the surface ([`lift`]) for drawing.
//!
//! Making the geometry is most of a suggestion's time on a large model, so the editor asks
//! for [`Detail::Plan`] first after each edit, draws it, and then asks for the geometry's
//! verdict. A plan-only suggestion knows no dropped units, and a later texture on the same
//! object is planned on the mesh without the earlier one's geometry.
//!
//! A second texture on the same object works on the first one's result, as in `apply`, so
//! only the first texture on an object reuses the cached BVH, adjacency and charts.
//!
//! # Complexity
//! Per suggestion: parsing and projection O(k log n) for k demonstrated points on n faces;
//! copying the cached BVH and adjacency O(n); region selection as its method; a cached chart
//! O(r) to find and copy for a region of r faces, else one ARAP solve; the pattern and the
//! geometry as in `apply`; lifting O(u·s) for u units of s outline vertices each.
//!
//! # Errors
//! [`PipelineError`], as `tabby suggest` reports it: bad hints, an object that is not a solid,
//! a point off the surface, a region, chart or pattern that cannot be made.

pub mod cache;
pub mod laid;
pub mod lift;

pub use cache::{CHARTS_KEPT, ChartCache, FoundRegion, REGIONS_KEPT, RegionCache};

use super::model::{self, Source, Target};
use super::plan::plan_texture_reusing;
use super::report::{HintsSource, Timings, Tool};
use super::stage::{TextureJob, Textured, make};
use super::suggest::SuggestReport;
use super::{Before, HintsText, Loaded, ObjectJob, PipelineError, RunOptions, each_texture};
use crate::hints;
use crate::io::{Format, ReadError, Unit};
use crate::mesh::Mesh;
use crate::mesh::adjacency::Adjacency;
use crate::mesh::bvh::Bvh;
use crate::mesh::weld::{WeldOptions, weld};
use lift::ChartLift;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How much of `apply` a suggestion runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Detail {
    /// Only the plan: the region, its chart and every unit's place.
    Plan,
    /// The plan and the geometry, made as `apply` makes it (without verification), to tell
    /// which units `apply` would drop: what `tabby suggest` does.
    Geometry,
}

/// What planning takes from an earlier suggestion on the same, unchanged mesh.
pub struct Reuse<'a> {
    /// The mesh's BVH.
    pub bvh: &'a Bvh,
    /// The mesh's adjacency.
    pub adjacency: &'a Adjacency,
    /// Its regions' charts.
    pub charts: &'a mut ChartCache,
    /// Its regions.
    pub regions: &'a mut RegionCache,
}

/// An object of the session's model: its welded mesh, and once a suggestion named it, what
/// texturing it needs.
struct SessionObject {
    welded: Mesh,
    solid: Option<Solid>,
}

/// A validated object's cached state.
struct Solid {
    before: Before,
    bvh: Bvh,
    adjacency: Adjacency,
    charts: ChartCache,
    regions: RegionCache,
}

/// An object as the editor shows it.
pub struct ShownObject<'a> {
    /// Its name, or `#id`, or `#index`, as errors name it.
    pub label: &'a str,
    /// Its welded mesh, in its own frame.
    pub mesh: &'a Mesh,
    /// Where the build plate holds it (its first build item; the identity for STL and OBJ).
    pub placement: glam::DAffine3,
}

/// One model, loaded once, answering suggestions for hints that change.
pub struct Session {
    model_path: PathBuf,
    hints_path: PathBuf,
    format: Format,
    /// The unit the file states (a 3MF's), before the hints' `model_units`.
    stored_unit: Unit,
    /// The model as read; lent to each suggestion and given back.
    source: Option<Source>,
    /// Its objects as read, in the file's order; lent to each suggestion and given back.
    targets: Vec<Target>,
    objects: Vec<SessionObject>,
}

/// One texture of a live suggestion, ready to draw.
#[derive(Clone, Debug, Serialize)]
pub struct LiveTexture {
    /// The object (an index into [`Session::objects`]).
    pub object: usize,
    /// The region's faces, as indices into the shown object's mesh; `None` when an earlier
    /// texture on the same object changed its mesh.
    pub region_faces: Option<Vec<u32>>,
    /// Every unit the pattern placed, in the report's order.
    pub units: Vec<LiveUnit>,
}

/// One placed unit on the surface, in the object's frame and the model's unit.
#[derive(Clone, Debug, Serialize)]
pub struct LiveUnit {
    /// Its centre on the surface.
    pub center: [f64; 3],
    /// The surface's outward normal there.
    pub normal: [f64; 3],
    /// Its outline on the surface: pieces of polyline, closed where a piece is the whole ring
    /// (its first point repeated at the end); a piece ends where the outline leaves the chart.
    pub outline: Vec<Vec<[f64; 3]>>,
    /// The demonstrated unit it is (from 0), if it is one.
    pub demonstrated: Option<usize>,
    /// `apply` would drop it (the report's `dropped` says why).
    pub dropped: bool,
}

/// Where a suggestion's time went, in seconds, stage by stage (summed over its textures).
#[derive(Clone, Debug, Default, Serialize)]
pub struct LiveStages {
    /// Parsing the hints and lending the model (validating an object the first time).
    pub parse: f64,
    /// Projecting the demonstration and selecting the region (or finding it kept).
    pub region: f64,
    /// Charting the region (or finding the chart kept).
    pub chart: f64,
    /// Placing the units in the chart (the pattern).
    pub pattern: f64,
    /// Laying each unit at its true size by its own map of the surface.
    pub true_size: f64,
    /// Making the geometry ([`Detail::Geometry`] only).
    pub geometry: f64,
    /// Lifting every unit's centre and outline to the surface for drawing.
    pub lift: f64,
}

/// A suggestion for the editor: the report `tabby suggest --json` prints, and each texture's
/// units on the surface.
#[derive(Clone, Debug, Serialize)]
pub struct LiveSuggestion {
    /// As `tabby suggest --json`.
    pub report: SuggestReport,
    /// Per texture, what to draw.
    pub textures: Vec<LiveTexture>,
    /// Whether the geometry was made, so that `dropped` is known.
    pub geometry: bool,
    /// The hints' length per model length: a point in the model's frame times this is the
    /// point as the hints write it.
    pub hints_per_model_unit: f64,
    /// Charts taken from the cache, and made, over the session so far.
    pub charts_reused: usize,
    /// Charts made over the session so far.
    pub charts_made: usize,
    /// Regions taken from the cache over the session so far.
    pub regions_reused: usize,
    /// Units of this suggestion whose outline at its true size was kept from an earlier one.
    pub units_kept: usize,
    /// Units of this suggestion laid at their true size afresh.
    pub units_laid: usize,
    /// Where the suggestion's time went.
    pub stages: LiveStages,
    /// The suggestion's own time, in seconds.
    pub seconds: f64,
}

impl Session {
    /// Reads the model at `model_path` (as `apply` does, within `options.limits`) and welds
    /// its objects. Its hints file is the sidecar beside it.
    ///
    /// # Errors
    /// [`PipelineError::Model`] for a model that cannot be read.
    pub fn open(model_path: &Path, options: &RunOptions) -> Result<Session, PipelineError> {
        let format = Format::from_path(model_path).ok_or_else(|| ReadError::UnknownFormat {
            path: model_path.to_owned(),
        })?;
        let (source, targets, stored_unit) = model::read(model_path, format, options.limits.model)?;
        let objects = (targets.iter())
            .map(|t| SessionObject {
                welded: weld(&t.mesh, &WeldOptions::DEFAULT).mesh,
                solid: None,
            })
            .collect();
        Ok(Session {
            model_path: model_path.to_owned(),
            hints_path: hints::sidecar_path(model_path),
            format,
            stored_unit,
            source: Some(source),
            targets,
            objects,
        })
    }

    /// The model file.
    pub fn model_path(&self) -> &Path {
        &self.model_path
    }

    /// The hints file the session's hints belong to: the sidecar beside the model.
    pub fn hints_path(&self) -> &Path {
        &self.hints_path
    }

    /// The model's objects, welded, as the editor shows them.
    pub fn objects(&self) -> impl Iterator<Item = ShownObject<'_>> {
        (self.targets.iter().zip(&self.objects)).map(|(t, o)| ShownObject {
            label: &t.label,
            mesh: &o.welded,
            placement: t.placements.first().copied().unwrap_or_default(),
        })
    }

    /// The model's unit in millimetres, when hints do not say otherwise (`model_units`).
    pub fn model_unit_mm(&self) -> f64 {
        match self.format {
            Format::ThreeMf => self.stored_unit.in_mm(),
            _ => Unit::default().in_mm(),
        }
    }

    /// What `apply` would do with the hints `text` (the text of a hints file, read as if it
    /// were the sidecar beside the model): as [`super::suggest()`] without its preview, with
    /// every unit lifted to the surface.
    ///
    /// # Errors
    /// See the [module documentation](self).
    pub fn suggest(
        &mut self,
        text: &str,
        detail: Detail,
        options: &RunOptions,
    ) -> Result<LiveSuggestion, PipelineError> {
        let hints_path = self.hints_path.clone();
        self.suggest_as(text, &hints_path, detail, options)
    }

    /// As [`Session::suggest`], with the hints read as if they were the file `hints_path`:
    /// their errors name it and their side files (SVG units) are found beside it (the editor
    /// reads an uploaded unit from where it waits before it is saved).
    ///
    /// # Errors
    /// See the [module documentation](self).
    pub fn suggest_as(
        &mut self,
        text: &str,
        hints_path: &Path,
        detail: Detail,
        options: &RunOptions,
    ) -> Result<LiveSuggestion, PipelineError> {
        let started = Instant::now();
        let options = &RunOptions {
            separate_volume: false,
            ..*options
        };
        let mut loaded = self.lend(text, hints_path)?;
        let parse_seconds = started.elapsed().as_secs_f64();
        let mut timings = Timings::default();
        let mut warnings = Vec::new();
        let mut live = LiveTextures::new(self.objects.len(), detail, options);
        let objects = &mut self.objects;
        let result = each_texture(
            &mut loaded,
            hints_path,
            options,
            &mut timings,
            &mut warnings,
            &mut |mesh, job, timings, warnings| live.texture(objects, mesh, job, timings, warnings),
        );
        let objects_seen = super::suggest::extents(&loaded.objects);
        let hints_file = self.give_back(loaded);
        let textures = result?;
        let unit = hints_file.model_unit(self.format, self.stored_unit)?;
        let stages = LiveStages {
            parse: parse_seconds,
            region: timings.region,
            chart: timings.chart,
            pattern: timings.pattern,
            true_size: timings.true_size,
            geometry: timings.texture,
            lift: live.lift_seconds,
        };
        let report = SuggestReport {
            tool: Tool::THIS,
            model: self.model_path.display().to_string(),
            hints: HintsSource {
                path: hints_path.display().to_string(),
                sha256: hints_file.hash.clone(),
            },
            objects: objects_seen,
            textures,
            warnings,
            timings,
        };
        let (charts_reused, charts_made, regions_reused) = self.reuse_counts();
        Ok(LiveSuggestion {
            report,
            textures: live.textures,
            geometry: detail == Detail::Geometry,
            hints_per_model_unit: 1.0 / hints_file.scale_to(unit),
            charts_reused,
            charts_made,
            regions_reused,
            units_kept: live.units_kept,
            units_laid: live.units_laid,
            stages,
            seconds: started.elapsed().as_secs_f64(),
        })
    }

    /// Charts taken from the caches, charts made, and regions taken from the caches, over the
    /// session so far.
    fn reuse_counts(&self) -> (usize, usize, usize) {
        let solids = || self.objects.iter().filter_map(|o| o.solid.as_ref());
        let charts_reused = solids().map(|s| s.charts.hits()).sum();
        let charts_made = solids().map(|s| s.charts.misses()).sum();
        let regions_reused = solids().map(|s| s.regions.hits()).sum();
        (charts_reused, charts_made, regions_reused)
    }

    /// Parses the hints `text`, validates the objects they texture (once per object), and
    /// lends the model and its objects to a run.
    fn lend(&mut self, text: &str, hints_path: &Path) -> Result<Loaded, PipelineError> {
        let hints_file = hints::parse(text, hints_path)?;
        let unit = hints_file.model_unit(self.format, self.stored_unit)?;
        let hints = hints_file.in_unit(unit);
        let located = HintsText {
            text,
            path: hints_path,
        };
        let mut assignment = Vec::with_capacity(hints.textures.len());
        for (i, t) in hints.textures.iter().enumerate() {
            let k = model::pick_object(&self.targets, t.object.as_ref(), &located, i)?;
            if self.objects[k].solid.is_none() {
                let (welded, before) = super::weld_solid(&self.targets[k], &self.model_path)?;
                self.objects[k] = SessionObject {
                    solid: Some(Solid {
                        before,
                        bvh: Bvh::new(&welded),
                        adjacency: Adjacency::new(&welded),
                        charts: ChartCache::default(),
                        regions: RegionCache::default(),
                    }),
                    welded,
                };
            }
            assignment.push(k);
        }
        let source = self.source.take().expect("the session holds its model");
        let objects = std::mem::take(&mut self.targets)
            .into_iter()
            .zip(&self.objects)
            .enumerate()
            .map(|(k, (target, o))| {
                let mut job = ObjectJob::new(target);
                if let Some(solid) = o.solid.as_ref().filter(|_| assignment.contains(&k)) {
                    job.mesh = Some(o.welded.clone());
                    job.before = Some(solid.before);
                }
                job
            })
            .collect();
        Ok(Loaded {
            text: text.to_owned(),
            hints_file,
            hints,
            source,
            objects,
            unit,
            assignment,
        })
    }

    /// Takes the model and its objects back from a run, returning the hints it read.
    fn give_back(&mut self, loaded: Loaded) -> hints::Hints {
        self.source = Some(loaded.source);
        self.targets = loaded.objects.into_iter().map(|o| o.target).collect();
        loaded.hints_file
    }
}

/// The textures of one suggestion, as the editor draws them, gathered texture by texture.
struct LiveTextures<'o> {
    detail: Detail,
    options: &'o RunOptions<'o>,
    textures: Vec<LiveTexture>,
    /// Per object, whether no texture has worked on it yet in this suggestion (only the first
    /// texture on an object works on the mesh the caches were made of).
    fresh: Vec<bool>,
    lift_seconds: f64,
    units_kept: usize,
    units_laid: usize,
}

impl<'o> LiveTextures<'o> {
    fn new(objects: usize, detail: Detail, options: &'o RunOptions<'o>) -> LiveTextures<'o> {
        LiveTextures {
            detail,
            options,
            textures: Vec::new(),
            fresh: vec![true; objects],
            lift_seconds: 0.0,
            units_kept: 0,
            units_laid: 0,
        }
    }

    /// Plans one texture (with the object's caches when it is the first on its object), makes
    /// its geometry with [`Detail::Geometry`], and lifts its units to the surface: the
    /// texture's step of `each_texture` for a live suggestion.
    fn texture(
        &mut self,
        objects: &mut [SessionObject],
        mesh: Mesh,
        job: &TextureJob,
        timings: &mut Timings,
        warnings: &mut Vec<String>,
    ) -> Result<Textured, PipelineError> {
        let (detail, options) = (self.detail, self.options);
        let shown = std::mem::replace(&mut self.fresh[job.object], false);
        let reuse = (objects[job.object].solid.as_mut())
            .filter(|_| shown)
            .map(|s| Reuse {
                bvh: &s.bvh,
                adjacency: &s.adjacency,
                charts: &mut s.charts,
                regions: &mut s.regions,
            });
        let plan = plan_texture_reusing(&mesh, reuse, job, options, timings, warnings)?;
        if let Some(laid) = &plan.lookup.laid {
            let (kept, made) = laid.last_call();
            self.units_kept += kept;
            self.units_laid += made;
        }
        let made = match detail {
            Detail::Geometry => {
                let t = Instant::now();
                let made = make(&mesh, job, &plan, options)?;
                timings.texture += t.elapsed().as_secs_f64();
                Some(made)
            }
            Detail::Plan => None,
        };
        let dropped = made.as_ref().map_or(&[][..], |m| &m.report.dropped[..]);
        let t = Instant::now();
        let units = ChartLift::new(&mesh, &plan.chart, &plan.lookup).units(&plan, dropped);
        self.lift_seconds += t.elapsed().as_secs_f64();
        self.textures.push(LiveTexture {
            object: job.object,
            region_faces: shown.then(|| plan.chart.faces.clone()),
            units,
        });
        Ok(made.unwrap_or(Textured {
            mesh,
            report: plan.report,
            part: None,
            faces: None,
        }))
    }
}
