//! `tabby suggest MODEL [--hints FILE] [--png FILE] [--json]`: what `apply` would do, and a
//! preview, without writing geometry.

use super::apply::pipeline_failure;
use super::limits::LimitArgs;
use super::{CliError, Exit, io_exit};
use clap::Args;
use std::path::PathBuf;
use tabby::hints;
use tabby::io::atomic;
use tabby::pipeline::{self, RunOptions};

/// Arguments of `tabby suggest`.
#[derive(Args)]
pub struct SuggestArgs {
    /// The model (.stl, .obj or .3mf).
    model: PathBuf,
    /// The hints file. Default: the sidecar beside the model (`part.tabby.json`).
    #[arg(long)]
    hints: Option<PathBuf>,
    /// Write a preview: the model shaded, the region tinted, the units drawn on it.
    #[arg(long)]
    png: Option<PathBuf>,
    /// The preview's size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "1024x768", value_parser = parse_size)]
    size: (u32, u32),
    /// Print the report as JSON on stdout instead of a summary.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    limits: LimitArgs,
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once('x')
        .ok_or("expected WIDTHxHEIGHT, e.g. 1024x768")?;
    let n = |v: &str| match v.parse::<u32>() {
        Ok(n) if (16..=8192).contains(&n) => Ok(n),
        _ => Err(format!("{v:?} is not a size from 16 to 8192")),
    };
    Ok((n(w)?, n(h)?))
}

/// Runs `tabby suggest`.
pub fn run(args: &SuggestArgs) -> Result<Exit, CliError> {
    let hints_path = args
        .hints
        .clone()
        .unwrap_or_else(|| hints::sidecar_path(&args.model));
    let (w, h) = args.size;
    args.limits.limit_memory(args.json)?;
    let options = args.limits.options(RunOptions::DEFAULT);
    let s = pipeline::suggest(&args.model, &hints_path, &options, w, h)
        .map_err(|e| pipeline_failure(args.json, &e))?;
    if let Some(png) = &args.png {
        atomic::write(png, &s.preview.to_png()).map_err(|e| CliError {
            code: io_exit(&e),
            message: format!("{}: {e}", png.display()),
        })?;
    }
    if args.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&s.report).expect("reports serialize")
        );
        return Ok(Exit::Ok);
    }
    let point = |p: &[f64; 3]| format!("[{:.2}, {:.2}, {:.2}]", p[0], p[1], p[2]);
    for o in &s.report.objects {
        outln!(
            "object {}: {} triangles, box {} to {} in the file's frame (slicers re-centre a \
             model on their bed: coordinates read in a slicer are not the file's)",
            o.object,
            o.triangles,
            point(&o.min),
            point(&o.max)
        );
    }
    for t in &s.report.textures {
        print_texture(t);
    }
    for w in &s.report.warnings {
        outln!("warning: {w}");
    }
    if let Some(png) = &args.png {
        outln!("preview: {}", png.display());
    }
    Ok(Exit::Ok)
}

/// Prints what a texture would be: its units and pattern, why, its axes and snap, its region
/// and its chart.
fn print_texture(t: &pipeline::report::TextureReport) {
    let p = &t.pattern;
    outln!(
        "texture {}: {} {} unit{} ({:?} pattern) on object {}",
        t.index,
        p.units,
        t.kind,
        if p.units == 1 { "" } else { "s" },
        p.pattern,
        t.object
    );
    if let Some(reason) = &p.reason {
        outln!("  why: {reason}");
    }
    if !p.spacing.is_empty() {
        let axes: Vec<String> = p
            .steps
            .iter()
            .map(|s| format!("[{:.3}, {:.3}]", s[0], s[1]))
            .collect();
        outln!(
            "  axes {} (UV, mm), spacing {:?} mm, {} dropped at the border",
            axes.join(" and "),
            p.spacing
                .iter()
                .map(|s| (s * 1000.0).round() / 1000.0)
                .collect::<Vec<_>>(),
            p.dropped_outside
        );
    }
    if let Some(snap) = &p.snap {
        outln!(
            "  snapped by {:.2}% so that a whole number of units goes around",
            snap.relative_change * 100.0
        );
    }
    outln!(
        "  region: {} — {} faces, {:.1} area, border {:.1}",
        t.region.method,
        t.region.faces,
        t.region.area,
        t.region.border_length
    );
    let c = &t.chart;
    outln!(
        "  chart: {:?}, scale {:.4}, angle error median {:.2}° p95 {:.2}°, area error p95 {:.2}%",
        c.topology,
        c.scale,
        c.angle_error_degrees.median,
        c.angle_error_degrees.p95,
        c.area_error.p95 * 100.0
    );
}
