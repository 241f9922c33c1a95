//! `tabby check FILE...`: is each model a printable solid?
//!
//! Each object is welded, then validated; a 3MF object made of several parts (mesh objects
//! placed by components, or PrusaSlicer volumes) is checked part by part, its model parts
//! only: a modifier, a negative volume or a support blocker or enforcer is not printed, so it
//! is listed and neither validated nor counted in the volume. A file passes when every object is closed,
//! edge-manifold, consistently oriented and of positive volume; non-manifold vertices,
//! self-intersections, degenerate and duplicate faces are warnings, which fail it only with
//! `--strict`.

use super::{CliError, Exit};
use clap::Args;
use serde::Serialize;
use std::path::{Path, PathBuf};
use tabby::io::threemf::PartKind;
use tabby::io::{self, Format, Unit, threemf};
use tabby::mesh::validate::{Findings, ValidateOptions, ValidationReport, validate};
use tabby::mesh::weld::{WeldOptions, weld};

/// Arguments of `tabby check`.
#[derive(Args)]
pub struct CheckArgs {
    /// The models to check (.stl, .obj or .3mf).
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Print the full report as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Fail on warnings too: non-manifold vertices, self-intersections, degenerate or
    /// duplicate faces.
    #[arg(long)]
    strict: bool,
    /// Skip the self-intersection search, the slowest check.
    #[arg(long)]
    no_self_intersections: bool,
}

/// The whole `--json` report.
#[derive(Serialize)]
struct CheckReport {
    /// Whether every file passed.
    passed: bool,
    files: Vec<FileReport>,
}

/// One file's verdict: the conjunction over its objects, then each object's details.
#[derive(Serialize, Default)]
struct FileReport {
    path: PathBuf,
    /// Set when the file could not be read; then nothing else is.
    #[serde(skip_serializing_if = "Option::is_none")]
    error: Option<String>,
    unit: Unit,
    closed: bool,
    edge_manifold: bool,
    oriented: bool,
    positive_volume: bool,
    /// Closed, edge-manifold, oriented and of positive volume.
    printable: bool,
    /// Printable with no warnings.
    clean: bool,
    /// Whether this file passed, with `--strict` taken into account.
    passed: bool,
    errors: Vec<String>,
    warnings: Vec<String>,
    /// How many objects the file holds; `objects` lists each part of an object made of parts.
    object_count: usize,
    objects: Vec<ObjectReport>,
    /// The parts of objects made of parts that are not printed (modifiers, negative volumes,
    /// support blockers and enforcers): not checked.
    not_printed: Vec<NotPrinted>,
}

/// A part that the slicer does not print.
#[derive(Serialize)]
struct NotPrinted {
    /// `object / part`.
    name: String,
    /// Its OrcaSlicer / Bambu Studio `subtype` (`modifier_part`, `negative_part`, …).
    kind: &'static str,
}

/// What [`read_parts`] finds in a file.
struct Parts {
    /// Each object, or each model part of an object made of parts.
    model: io::Model,
    /// How many objects the file holds.
    object_count: usize,
    /// The parts that are not printed.
    not_printed: Vec<NotPrinted>,
}

#[derive(Serialize)]
struct ObjectReport {
    name: Option<String>,
    id: Option<u32>,
    /// Triangles as the file stores them, before welding.
    triangles_read: usize,
    /// Input vertices merged into others by welding.
    merged_vertices: usize,
    /// Input triangles removed by welding because two corners became one.
    removed_slivers: Findings<u32>,
    validation: ValidationReport,
}

/// Runs `tabby check`.
pub fn run(args: &CheckArgs) -> Result<Exit, CliError> {
    let options = ValidateOptions {
        self_intersections: !args.no_self_intersections,
        ..ValidateOptions::DEFAULT
    };
    let mut worst = Exit::Ok;
    let mut files = Vec::new();
    for path in &args.files {
        let report = match read_parts(path) {
            Ok(parts) => FileReport {
                object_count: parts.object_count,
                not_printed: parts.not_printed,
                ..check_model(path, parts.model, &options, args.strict)
            },
            Err(e) => {
                let code = CliError::from(e);
                worst = worst.max(code.code);
                FileReport {
                    path: path.clone(),
                    error: Some(code.message),
                    ..FileReport::default()
                }
            }
        };
        if report.error.is_none() && !report.passed {
            worst = worst.max(Exit::Failed);
        }
        if !args.json {
            print_summary(&report);
        }
        files.push(report);
    }
    if args.json {
        let report = CheckReport {
            passed: worst == Exit::Ok,
            files,
        };
        let text = serde_json::to_string_pretty(&report).map_err(|e| CliError {
            code: Exit::Environment,
            message: e.to_string(),
        })?;
        outln!("{text}");
    }
    Ok(worst)
}

/// The model at `path`, with each 3MF object that a slicer sees as several parts (mesh
/// objects placed by components, or PrusaSlicer volumes) given as its model parts, named
/// `object / part`: a slicer prints the union of an object's model parts, and each must be a
/// solid. The parts it does not print are listed apart.
fn read_parts(path: &Path) -> Result<Parts, io::ReadError> {
    if Format::from_path(path) != Some(Format::ThreeMf) {
        return io::read_path(path).map(|model| Parts {
            object_count: model.objects.len(),
            model,
            not_printed: Vec::new(),
        });
    }
    let bytes = io::read_bytes(path, io::file::FileLimits::DEFAULT.model)?;
    let package = threemf::read(&bytes).map_err(|source| io::ReadError::ThreeMf {
        path: path.to_owned(),
        source,
    })?;
    let mut model = package.to_model();
    let objects = std::mem::take(&mut model.objects);
    let object_count = objects.len();
    let mut not_printed = Vec::new();
    for o in objects {
        let parts =
            o.id.and_then(|id| package.slicer_parts(id))
                .filter(|p| p.len() > 1);
        let Some(parts) = parts else {
            model.objects.push(o);
            continue;
        };
        let object = o.name.clone().or(o.id.map(|id| format!("#{id}")));
        for (k, p) in parts.into_iter().enumerate() {
            let part = p.name.clone().unwrap_or_else(|| format!("part {}", k + 1));
            let name = match &object {
                Some(o) => format!("{o} / {part}"),
                None => part,
            };
            if p.kind != PartKind::Model {
                not_printed.push(NotPrinted {
                    name,
                    kind: p.kind.spelling(),
                });
                continue;
            }
            model.objects.push(io::Object {
                name: Some(name),
                id: None,
                mesh: p.mesh,
            });
        }
    }
    Ok(Parts {
        model,
        object_count,
        not_printed,
    })
}

fn check_model(
    path: &Path,
    model: io::Model,
    options: &ValidateOptions,
    strict: bool,
) -> FileReport {
    let mut report = FileReport {
        path: path.to_owned(),
        unit: model.unit,
        closed: true,
        edge_manifold: true,
        oriented: true,
        positive_volume: true,
        warnings: model.warnings.clone(),
        ..FileReport::default()
    };
    let several = model.objects.len() > 1;
    for (i, object) in model.objects.into_iter().enumerate() {
        let welded = weld(&object.mesh, &WeldOptions::DEFAULT);
        let v = validate(&welded.mesh, options);
        report.closed &= v.boundary_edges.is_empty();
        report.edge_manifold &= v.non_manifold_edges.is_empty();
        report.oriented &= v.inconsistent_edges.is_empty();
        report.positive_volume &= v.volume > 0.0;
        let label = match (&object.name, several) {
            (Some(name), _) => format!("object {name:?}: "),
            (None, true) => format!("object {}: ", i + 1),
            (None, false) => String::new(),
        };
        report
            .errors
            .extend(v.errors().into_iter().map(|e| format!("{label}{e}")));
        report
            .warnings
            .extend(v.warnings().into_iter().map(|w| format!("{label}{w}")));
        let removed_slivers = Findings::collect(welded.removed_slivers, options.max_listed);
        if !removed_slivers.is_empty() {
            report.warnings.push(format!(
                "{label}welding removed {} zero-area slivers, first input triangles {:?}",
                removed_slivers.count, removed_slivers.first
            ));
        }
        report.objects.push(ObjectReport {
            name: object.name,
            id: object.id,
            triangles_read: object.mesh.triangles.len(),
            merged_vertices: welded.merged_vertices,
            removed_slivers,
            validation: v,
        });
    }
    report.printable = report.errors.is_empty();
    report.clean = report.printable
        && report
            .objects
            .iter()
            .all(|o| o.validation.is_strictly_clean());
    report.passed = if strict {
        report.clean
    } else {
        report.printable
    };
    report
}

fn print_summary(r: &FileReport) {
    let path = r.path.display();
    if let Some(e) = &r.error {
        outln!("{path}: unreadable\n  error: {e}");
        return;
    }
    let verdict = match (r.printable, r.clean) {
        (true, true) => "printable",
        (true, false) => "printable, with warnings",
        (false, _) => "NOT printable",
    };
    let triangles: usize = r.objects.iter().map(|o| o.validation.triangles).sum();
    let volume: f64 = r.objects.iter().map(|o| o.validation.volume).sum();
    let unit = match r.unit {
        Unit::Millimeter => "mm³".to_string(),
        u => format!("cubic {}s", u.name()),
    };
    let n = r.objects.len();
    let plural = |n: usize| if n == 1 { "" } else { "s" };
    let objects = match r.object_count {
        objects if objects == n => format!("{n} object{}", plural(n)),
        objects => format!("{objects} object{}, {n} parts", plural(objects)),
    };
    outln!("{path}: {verdict}: {objects}, {triangles} triangles, volume {volume:.6} {unit}");
    for o in &r.objects {
        if o.validation.component_count > 1 || n > 1 {
            outln!(
                "  {}: {} triangles, {}",
                o.name.as_deref().unwrap_or("object"),
                o.validation.triangles,
                describe_components(&o.validation)
            );
        }
    }
    for p in &r.not_printed {
        outln!("  {}: {}, not printed, not checked", p.name, p.kind);
    }
    for e in &r.errors {
        outln!("  error: {e}");
    }
    for w in &r.warnings {
        outln!("  warning: {w}");
    }
}

/// "1 component of genus 0", "40 components, each of genus 11", "3 components of genus 0, 1, -".
fn describe_components(v: &ValidationReport) -> String {
    let genus: Vec<String> = v
        .components
        .iter()
        .map(|c| c.genus.map_or("-".into(), |g| g.to_string()))
        .collect();
    let n = v.component_count;
    let plural = if n == 1 { "" } else { "s" };
    if genus.len() > 1 && genus.iter().all(|g| *g == genus[0]) && genus.len() == n {
        format!("{n} components, each of genus {}", genus[0])
    } else {
        let more = if genus.len() > 8 || genus.len() < n {
            ", …"
        } else {
            ""
        };
        let shown: Vec<&str> = genus.iter().take(8).map(String::as_str).collect();
        format!("{n} component{plural} of genus {}{more}", shown.join(", "))
    }
}
