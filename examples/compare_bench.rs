//! Compares tabby's image fill with two displacement tools on one cylinder, one image, one
//! tile size and one depth, in one run: BumpMesh (CNC Kitchen's texturizer: its own export
//! pipeline under Node, driven by `scripts/bumpmesh-cylinder.mjs`) and OpenSCAD with BOSL2's
//! `cyl(..., texture=...)`.
//!
//! The cylinder is r = 15 mm, h = 40 mm, 384 triangles (48 slices, 3 bands and the caps). The
//! tile is 20 mm square (what BumpMesh's benchmark sets: half the model's largest side) and
//! 0.5 mm deep (its amplitude). tabby fills the cylinder's side with the image
//! (`"pattern": "fill"`, the default tolerance of 0.02 mm unless `--tolerance` gives one); BumpMesh displaces the side (its
//! cylindrical projection, the tile snapped to a whole number round as its "seamless wrap"
//! does, the caps masked) subdivided to its refine length (0.2 mm unless given), then
//! decimates it as its export does; BOSL2 runs twice at the same
//! tile size and depth: its built-in texture of the same name (`dots` unless given, a small
//! tile mesh of its own, not the image), and like for like, the image itself as a BOSL2 height
//! field (a 2D array of gray levels, `texture=` takes one), box-filtered down to
//! `--bosl2-pixels N` pixels a side (64 unless given: BOSL2 makes two triangles per pixel of
//! every tile, so the full image would be millions of triangles).
//!
//! Each tool runs as it does for a user: tabby in this process (`pipeline::run`, as
//! `tabby apply`), the others as child processes, first (a child's peak memory from `wait4`
//! includes its parent's at the fork, so they run while this process is small). The table
//! gives each one's wall time, its processor time (user and system) and its peak resident
//! memory (`wait4`'s of each child, then `getrusage` of this process for tabby) and its
//! output's triangles, then tabby's ratios (the processor time is the steadier figure on a
//! loaded machine). A tool
//! whose folder is not given, or whose program is missing, is skipped with a line saying why.
//!
//! Then `scripts/deviation.py` (under `TABBY_PYTHON`, else `python3`, with numpy and trimesh)
//! measures tabby's and BumpMesh's outputs, each against the surface its own mapping means
//! (tabby's wrapped, faded image; BumpMesh's cylindrical projection and `gray · amplitude`
//! offset), between the rims' fade bands: the mean, 95th percentile and greatest distance of
//! points sampled on the output's side from that surface, and the ratios of tabby's figures
//! to BumpMesh's.
//!
//! The image is `--image PNG` if given, else BumpMesh's `textures/dots.png` if its folder is
//! given, else the project's own `dots` map. A colour PNG is turned into gray (the mean of its
//! channels) for tabby, which reads gray images only.
//!
//! ```sh
//! cargo run --release --features manifold-cpp --example compare_bench -- \
//!     [--bumpmesh DIR] [--bosl2 DIR] [--image PNG] [--refine MM] [--tolerance MM] \
//!     [--bosl2-texture NAME] [--bosl2-pixels N]
//! ```
//!
//! `--bumpmesh` is a checkout of BumpMesh with `three` and `fflate` installed beside it
//! (`npm install three fflate`; nothing of it is part of this repository); `--bosl2` is a folder holding the `BOSL2` library folder
//! (what `OPENSCADPATH` names). The environment's `TABBY_BUMPMESH` and `TABBY_BOSL2` stand in
//! for the flags.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

#[path = "support/gray.rs"]
mod gray;
#[path = "support/peak.rs"]
mod peak;
#[path = "support/timed.rs"]
mod timed;
use gray::{box_filter, raw_gray, to_gray};
use tabby::mesh::primitives;
use tabby::pipeline::{self, RunOptions};
use tabby::shape::heightmaps::{self, GrayImage};

const RADIUS: f64 = 15.0;
const HEIGHT: f64 = 40.0;
const TILE: f64 = 20.0;
const DEPTH: f64 = 0.5;
/// tabby's default fade width at the rims; the deviation is measured between the bands.
const FADE: f64 = 1.0;
/// The cylinder's slices round.
const SLICES: u32 = 48;
/// The points the deviation script samples on each output.
const DEVIATION_SAMPLES: usize = 200_000;

/// One tool's figures.
struct Row {
    tool: String,
    seconds: f64,
    cpu_seconds: f64,
    peak_mib: f64,
    triangles: usize,
    /// The output and the surface it means, for the deviation script.
    measured: Option<(PathBuf, serde_json::Value)>,
}

/// What `scripts/deviation.py` found for one output.
struct Deviation {
    mean: f64,
    p95: f64,
    max: f64,
    vertex_median: f64,
}

/// What the command line asked for.
struct Args {
    bumpmesh: Option<PathBuf>,
    bosl2: Option<PathBuf>,
    image: Option<PathBuf>,
    refine: f64,
    tolerance: f64,
    bosl2_texture: String,
    bosl2_pixels: u32,
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        bumpmesh: std::env::var_os("TABBY_BUMPMESH").map(PathBuf::from),
        bosl2: std::env::var_os("TABBY_BOSL2").map(PathBuf::from),
        image: None,
        refine: 0.2,
        tolerance: RunOptions::DEFAULT.height_tolerance_mm,
        bosl2_texture: "dots".into(),
        bosl2_pixels: 64,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or(format!("{flag} needs a value"));
        match flag.as_str() {
            "--bumpmesh" => args.bumpmesh = Some(value()?.into()),
            "--bosl2" => args.bosl2 = Some(value()?.into()),
            "--image" => args.image = Some(value()?.into()),
            "--bosl2-texture" => args.bosl2_texture = value()?,
            "--bosl2-pixels" => {
                args.bosl2_pixels = value()?
                    .parse()
                    .ok()
                    .filter(|n: &u32| (2..=1024).contains(n))
                    .ok_or("--bosl2-pixels takes a whole number from 2 to 1024")?
            }
            "--tolerance" => args.tolerance = positive_length(&flag, &value()?)?,
            "--refine" => args.refine = positive_length(&flag, &value()?)?,
            other => return Err(format!("unknown argument {other}")),
        }
    }
    Ok(args)
}

/// `value` as a positive length, or an error naming `flag`.
fn positive_length(flag: &str, value: &str) -> Result<f64, String> {
    value
        .parse()
        .ok()
        .filter(|x: &f64| *x > 0.0 && x.is_finite())
        .ok_or(format!("{flag} takes a positive length in mm"))
}

fn main() {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("compare_bench: {e}");
            std::process::exit(2);
        }
    };
    if let Err(e) = run(&args) {
        eprintln!("compare_bench: {e}");
        std::process::exit(1);
    }
}

fn run(args: &Args) -> Result<(), String> {
    let dir = tempfile::tempdir().map_err(|e| format!("a temporary folder: {e}"))?;
    let mesh = primitives::cylinder(RADIUS, HEIGHT, SLICES, 3);
    let model = dir.path().join("cylinder.stl");
    write(&model, &tabby::io::stl::write_binary(&mesh, "cylinder"))?;
    let source = args.image.clone().or_else(|| {
        args.bumpmesh
            .as_ref()
            .map(|d| d.join("textures").join("dots.png"))
    });
    let (original, gray) = match &source {
        Some(path) => {
            let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
            (
                path.clone(),
                to_gray(&bytes).map_err(|e| format!("{}: {e}", path.display()))?,
            )
        }
        None => {
            let own = dir.path().join("dots-own.png");
            let img = heightmaps::dots(512, 8);
            write(&own, &img.encode())?;
            (own, img)
        }
    };
    let image = dir.path().join("tile.png");
    write(&image, &gray.encode())?;
    let raw = dir.path().join("tile.gray");
    write(&raw, &raw_gray(&gray))?;
    println!(
        "cylinder r {RADIUS} mm, h {HEIGHT} mm, {} triangles; image {} ({} × {}); tile {TILE} mm, depth {DEPTH} mm",
        mesh.triangles.len(),
        original.display(),
        gray.columns,
        gray.rows
    );
    // The others first: a child's peak memory (`wait4`) counts its parent's at the fork, so
    // they run while this process is still small; tabby's is this process's own afterwards.
    let mut others = Vec::new();
    match &args.bumpmesh {
        Some(d) => match bumpmesh(d, dir.path(), &model, &raw, args.refine) {
            Ok(r) => others.push(r),
            Err(e) => println!("BumpMesh skipped: {e}"),
        },
        None => println!("BumpMesh skipped: no --bumpmesh DIR (or TABBY_BUMPMESH)"),
    }
    match &args.bosl2 {
        Some(d) => {
            let builtin = BoslTexture::Builtin(args.bosl2_texture.clone());
            let field = BoslTexture::HeightField(box_filter(&gray, args.bosl2_pixels));
            for texture in [builtin, field] {
                match bosl2(d, dir.path(), &texture) {
                    Ok(r) => others.push(r),
                    Err(e) => println!("OpenSCAD + BOSL2 skipped: {e}"),
                }
            }
        }
        None => println!("OpenSCAD + BOSL2 skipped: no --bosl2 DIR (or TABBY_BOSL2)"),
    }
    let mut rows = vec![tabby_fill(dir.path(), &model, args.tolerance)?];
    rows.extend(others);
    print_table(&rows);
    print_deviations(&rows, &raw);
    Ok(())
}

/// The time, memory and triangles of every tool, and tabby's ratios.
fn print_table(rows: &[Row]) {
    println!();
    println!(
        "{:<36} {:>10} {:>10} {:>12} {:>12}",
        "tool", "time (s)", "cpu (s)", "peak (MiB)", "triangles"
    );
    for r in rows {
        println!(
            "{:<36} {:>10.2} {:>10.2} {:>12.1} {:>12}",
            r.tool, r.seconds, r.cpu_seconds, r.peak_mib, r.triangles
        );
    }
    let ours = &rows[0];
    for r in &rows[1..] {
        println!(
            "tabby vs {}: {:.1}× the speed ({:.1}× by processor time), {:.2} of the peak memory, {:.2} of the triangles",
            r.tool,
            r.seconds / ours.seconds,
            r.cpu_seconds / ours.cpu_seconds,
            ours.peak_mib / r.peak_mib,
            ours.triangles as f64 / r.triangles as f64
        );
    }
}

/// Each measurable output's deviation from the surface its tool means, and tabby's ratios.
fn print_deviations(rows: &[Row], image: &Path) {
    let mut found = Vec::new();
    for r in rows {
        let Some((mesh, mapping)) = &r.measured else {
            continue;
        };
        match deviation(mesh, mapping, image) {
            Ok(d) => found.push((r, d)),
            Err(e) => println!("deviation of {} skipped: {e}", r.tool),
        }
    }
    if found.is_empty() {
        return;
    }
    println!();
    println!(
        "deviation from each tool's own ideal surface, {} ≤ z ≤ {} mm (µm)",
        FADE,
        HEIGHT - FADE
    );
    println!(
        "{:<36} {:>12} {:>10} {:>10} {:>10} {:>14}",
        "tool", "triangles", "mean", "p95", "max", "vertex median"
    );
    for (r, d) in &found {
        println!(
            "{:<36} {:>12} {:>10.2} {:>10.2} {:>10.2} {:>14.3}",
            r.tool,
            r.triangles,
            1e3 * d.mean,
            1e3 * d.p95,
            1e3 * d.max,
            1e3 * d.vertex_median
        );
    }
    if let [(ours, a), (theirs, b), ..] = found.as_slice() {
        println!(
            "tabby vs {}: {:.2} of the triangles at {:.2} of the mean deviation, {:.2} of the p95, {:.2} of the max",
            theirs.tool,
            ours.triangles as f64 / theirs.triangles as f64,
            a.mean / b.mean,
            a.p95 / b.p95,
            a.max / b.max
        );
    }
}

/// `scripts/deviation.py` on `mesh` with `mapping` (the tool's own surface), the image `image`.
fn deviation(mesh: &Path, mapping: &serde_json::Value, image: &Path) -> Result<Deviation, String> {
    let mut spec = mapping.clone();
    let fields = serde_json::json!({
        "image": image,
        "radius": RADIUS,
        "height": HEIGHT,
        "slices": SLICES,
        "band": [FADE, HEIGHT - FADE],
        "samples": DEVIATION_SAMPLES,
        "seed": 1,
    });
    if let (Some(to), Some(from)) = (spec.as_object_mut(), fields.as_object()) {
        to.extend(from.clone());
    }
    let spec_path = mesh.with_extension("deviation.json");
    write(&spec_path, spec.to_string().as_bytes())?;
    let python = std::env::var_os("TABBY_PYTHON").unwrap_or_else(|| "python3".into());
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/deviation.py");
    let out = Command::new(&python)
        .arg(&script)
        .arg(mesh)
        .arg(&spec_path)
        .output()
        .map_err(|e| format!("{} does not run: {e}", python.to_string_lossy()))?;
    if !out.status.success() {
        return Err(format!(
            "deviation.py failed: {}",
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    let found: serde_json::Value =
        serde_json::from_slice(&out.stdout).map_err(|e| format!("deviation.py's output: {e}"))?;
    let number = |key: &str| {
        found[key]
            .as_f64()
            .ok_or(format!("deviation.py's output has no {key}"))
    };
    Ok(Deviation {
        mean: number("mean")?,
        p95: number("p95")?,
        max: number("max")?,
        vertex_median: number("vertex_median")?,
    })
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), String> {
    std::fs::write(path, bytes).map_err(|e| format!("{}: {e}", path.display()))
}

/// tabby's fill of the cylinder's side, in this process.
fn tabby_fill(dir: &Path, model: &Path, tolerance: f64) -> Result<Row, String> {
    let hints = serde_json::json!({
        "version": 1,
        "textures": [{
            "element": {
                "shape": { "image": { "file": "tile.png", "width": TILE, "height": TILE } },
                "kind": "bump",
                "depth": DEPTH
            },
            "demonstration": [{ "at": [RADIUS, 0.0, HEIGHT / 2.0] }],
            "pattern": "fill",
            "region": { "smooth": { "max_angle": 30 } }
        }]
    });
    let hints_path = dir.join("cylinder.tabby.json");
    write(&hints_path, hints.to_string().as_bytes())?;
    let options = RunOptions {
        height_tolerance_mm: tolerance,
        ..RunOptions::DEFAULT
    };
    let (start, cpu_start) = (Instant::now(), peak::cpu_seconds());
    let outcome = pipeline::run(model, &hints_path, &options).map_err(|e| e.to_string())?;
    let seconds = start.elapsed().as_secs_f64();
    let cpu_seconds = peak::cpu_seconds() - cpu_start;
    let triangles = outcome
        .report
        .verification
        .iter()
        .map(|v| v.triangles)
        .sum();
    let peak_mib = peak::peak_resident_mib();
    let t = &outcome.report.timings;
    println!(
        "tabby's stages: region {:.2} s, chart {:.2} s, texture {:.2} s, verify {:.2} s, write {:.2} s",
        t.region, t.chart, t.texture, t.verify, t.write
    );
    let output = dir.join("tabby.3mf");
    write(&output, &outcome.model)?;
    // The tile lattice after the snap: the image's +X along the first step (round the
    // cylinder), its +Y along the second (up), centred on the demonstrated point, which is
    // the prism's corner at angle 0.
    let steps = outcome
        .report
        .textures
        .first()
        .map(|t| t.pattern.spacing.clone())
        .unwrap_or_default();
    let [a, b] = match steps.as_slice() {
        [a, b, ..] => [*a, *b],
        _ => return Err(format!("tabby's report gives the steps {steps:?}, not two")),
    };
    let mapping = serde_json::json!({
        "tool": "tabby",
        "depth": DEPTH,
        "fade": FADE,
        "tile": [a, b],
        "origin": [0.0, HEIGHT / 2.0],
    });
    Ok(Row {
        tool: format!("tabby (fill, {tolerance} mm)"),
        seconds,
        cpu_seconds,
        peak_mib,
        triangles,
        measured: Some((output, mapping)),
    })
}

/// BumpMesh's export pipeline on the cylinder's side, driven by
/// `scripts/bumpmesh-cylinder.mjs` from its checkout `dir`, its output written in `out`.
fn bumpmesh(
    dir: &Path,
    out: &Path,
    model: &Path,
    image: &Path,
    refine: f64,
) -> Result<Row, String> {
    if !dir.join("js").join("exportPipeline.js").is_file() {
        return Err(format!("{} holds no js/exportPipeline.js", dir.display()));
    }
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/bumpmesh-cylinder.mjs");
    let output = out.join("bumpmesh.stl");
    let mut command = Command::new("node");
    command
        .current_dir(dir)
        .arg(&script)
        .arg(dir)
        .arg(model)
        .arg(image)
        .arg(TILE.to_string())
        .arg(DEPTH.to_string())
        .arg(refine.to_string())
        .arg("2000000")
        .arg(&output);
    let timed::ChildCost {
        seconds,
        cpu_seconds,
        peak_mib,
        stdout,
    } = timed::timed(command, "node")?;
    let triangles = stdout
        .lines()
        .find_map(|l| l.strip_prefix("BUMPMESH tris="))
        .and_then(|n| n.trim().parse().ok())
        .ok_or("its output has no BUMPMESH tris= line")?;
    let mut mapping: serde_json::Value = stdout
        .lines()
        .find_map(|l| l.strip_prefix("MAPPING "))
        .and_then(|m| serde_json::from_str(m).ok())
        .ok_or("its output has no MAPPING line")?;
    mapping["tool"] = "bumpmesh".into();
    Ok(Row {
        tool: format!("BumpMesh (cylindrical, {refine} mm)"),
        seconds,
        cpu_seconds,
        peak_mib,
        triangles,
        measured: Some((output, mapping)),
    })
}

/// What BOSL2's `texture=` is given.
enum BoslTexture {
    /// One of its built-in textures, by name.
    Builtin(String),
    /// A height field: rows of gray levels in `[0, 1]`, the top row first.
    HeightField(GrayImage),
}

/// OpenSCAD with BOSL2's textured cylinder of the same size.
fn bosl2(lib: &Path, dir: &Path, texture: &BoslTexture) -> Result<Row, String> {
    if !lib.join("BOSL2").join("std.scad").is_file() {
        return Err(format!("{} holds no BOSL2/std.scad", lib.display()));
    }
    let scad = dir.join("bosl2.scad");
    let stl = dir.join("bosl2.stl");
    let (value, tool) = match texture {
        BoslTexture::Builtin(name) => (format!("\"{name}\""), format!("OpenSCAD + BOSL2 ({name})")),
        BoslTexture::HeightField(img) => {
            let top = f64::from((1u32 << img.bits) - 1);
            let rows: Vec<String> = img
                .gray
                .chunks(img.columns as usize)
                .map(|row| {
                    let levels: Vec<String> = row
                        .iter()
                        .map(|&g| format!("{:.4}", f64::from(g) / top))
                        .collect();
                    format!("[{}]", levels.join(","))
                })
                .collect();
            (
                format!("[{}]", rows.join(",\n")),
                format!("OpenSCAD + BOSL2 (image {0}×{0})", img.columns),
            )
        }
    };
    write(
        &scad,
        format!(
            "include <BOSL2/std.scad>\ncyl(r={RADIUS}, h={HEIGHT}, texture={value}, \
             tex_size=[{TILE}, {TILE}], tex_depth={DEPTH}, $fn=48, anchor=BOT);\n"
        )
        .as_bytes(),
    )?;
    let mut command = Command::new("openscad");
    command
        .env("OPENSCADPATH", lib)
        .args(["--export-format", "binstl", "-o"])
        .arg(&stl)
        .arg(&scad);
    let timed::ChildCost {
        seconds,
        cpu_seconds,
        peak_mib,
        ..
    } = timed::timed(command, "openscad")?;
    let size = std::fs::metadata(&stl)
        .map_err(|e| format!("no output: {e}"))?
        .len();
    Ok(Row {
        tool,
        seconds,
        cpu_seconds,
        peak_mib,
        triangles: (size.saturating_sub(84) / 50) as usize,
        measured: None,
    })
}
