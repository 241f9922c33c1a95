//! Compares tabby's image fill with two displacement tools on one cylinder, one image, one
//! tile size and one depth, in one run: BumpMesh (CNC Kitchen's texturizer, its own
//! `bench-pipeline.mjs` under Node) and OpenSCAD with BOSL2's `cyl(..., texture=...)`.
//!
//! The cylinder is r = 15 mm, h = 40 mm, 384 triangles (48 slices, 3 bands and the caps). The
//! tile is 20 mm square (what BumpMesh's benchmark sets: half the model's largest side) and
//! 0.5 mm deep (its amplitude). tabby fills the cylinder's side with the image
//! (`"pattern": "fill"`, the default tolerance of 0.02 mm); BumpMesh displaces the whole
//! surface subdivided to its refine length (0.2 mm unless given); BOSL2 runs twice at the same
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
//! The image is `--image PNG` if given, else BumpMesh's `textures/dots.png` if its folder is
//! given, else the project's own `dots` map. A colour PNG is turned into gray (the mean of its
//! channels) for tabby, which reads gray images only.
//!
//! ```sh
//! cargo run --release --features manifold-cpp --example compare_bench -- \
//!     [--bumpmesh DIR] [--bosl2 DIR] [--image PNG] [--refine MM] [--bosl2-texture NAME] \
//!     [--bosl2-pixels N]
//! ```
//!
//! `--bumpmesh` is a checkout of BumpMesh with `three` and `fflate` installed beside it
//! (`npm install three fflate`); `--bosl2` is a folder holding the `BOSL2` library folder
//! (what `OPENSCADPATH` names). The environment's `TABBY_BUMPMESH` and `TABBY_BOSL2` stand in
//! for the flags.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

#[path = "support/peak.rs"]
mod peak;
#[path = "support/timed.rs"]
mod timed;
use tabby::mesh::primitives;
use tabby::pipeline::{self, RunOptions};
use tabby::shape::heightmaps::{self, GrayImage};

const RADIUS: f64 = 15.0;
const HEIGHT: f64 = 40.0;
const TILE: f64 = 20.0;
const DEPTH: f64 = 0.5;

/// One tool's figures.
struct Row {
    tool: String,
    seconds: f64,
    cpu_seconds: f64,
    peak_mib: f64,
    triangles: usize,
}

/// What the command line asked for.
struct Args {
    bumpmesh: Option<PathBuf>,
    bosl2: Option<PathBuf>,
    image: Option<PathBuf>,
    refine: f64,
    bosl2_texture: String,
    bosl2_pixels: u32,
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        bumpmesh: std::env::var_os("TABBY_BUMPMESH").map(PathBuf::from),
        bosl2: std::env::var_os("TABBY_BOSL2").map(PathBuf::from),
        image: None,
        refine: 0.2,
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
            "--refine" => {
                args.refine = value()?
                    .parse()
                    .ok()
                    .filter(|r: &f64| *r > 0.0)
                    .ok_or("--refine takes a positive length in mm")?
            }
            other => return Err(format!("unknown argument {other}")),
        }
    }
    Ok(args)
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
    let mesh = primitives::cylinder(RADIUS, HEIGHT, 48, 3);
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
        Some(d) => match bumpmesh(d, &model, &original, args.refine) {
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
    let mut rows = vec![tabby_fill(dir.path(), &model)?];
    rows.extend(others);
    println!();
    println!(
        "{:<36} {:>10} {:>10} {:>12} {:>12}",
        "tool", "time (s)", "cpu (s)", "peak (MiB)", "triangles"
    );
    for r in &rows {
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
    Ok(())
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), String> {
    std::fs::write(path, bytes).map_err(|e| format!("{}: {e}", path.display()))
}

/// The PNG `bytes` as an 8-bit gray image (colour channels averaged, alpha dropped).
fn to_gray(bytes: &[u8]) -> Result<GrayImage, String> {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().map_err(|e| e.to_string())?;
    let size = reader.output_buffer_size().ok_or("image too large")?;
    let mut buffer = vec![0u8; size];
    let frame = reader.next_frame(&mut buffer).map_err(|e| e.to_string())?;
    let channels = match frame.color_type {
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        png::ColorType::Indexed => return Err("an indexed image after expansion".into()),
    };
    let colour = channels.min(3);
    let gray = buffer[..frame.buffer_size()]
        .chunks_exact(channels)
        .map(|px| {
            let sum: u32 = px[..colour].iter().map(|&c| u32::from(c)).sum();
            (sum / colour as u32) as u16
        })
        .collect();
    Ok(GrayImage {
        columns: frame.width,
        rows: frame.height,
        bits: 8,
        gray,
        alpha: None,
    })
}

/// tabby's fill of the cylinder's side, in this process.
fn tabby_fill(dir: &Path, model: &Path) -> Result<Row, String> {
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
    let (start, cpu_start) = (Instant::now(), peak::cpu_seconds());
    let outcome =
        pipeline::run(model, &hints_path, &RunOptions::DEFAULT).map_err(|e| e.to_string())?;
    let seconds = start.elapsed().as_secs_f64();
    let cpu_seconds = peak::cpu_seconds() - cpu_start;
    let triangles = outcome
        .report
        .verification
        .iter()
        .map(|v| v.triangles)
        .sum();
    let t = &outcome.report.timings;
    println!(
        "tabby's stages: region {:.2} s, chart {:.2} s, texture {:.2} s, verify {:.2} s, write {:.2} s",
        t.region, t.chart, t.texture, t.verify, t.write
    );
    Ok(Row {
        tool: "tabby (fill, 0.02 mm)".into(),
        seconds,
        cpu_seconds,
        peak_mib: peak::peak_resident_mib(),
        triangles,
    })
}

/// BumpMesh's own benchmark on the cylinder.
fn bumpmesh(dir: &Path, model: &Path, image: &Path, refine: f64) -> Result<Row, String> {
    let script = dir.join("bench-pipeline.mjs");
    if !script.is_file() {
        return Err(format!("{} is missing", script.display()));
    }
    let mut command = Command::new("node");
    command
        .current_dir(dir)
        .arg(&script)
        .arg(model)
        .arg(image)
        .arg(refine.to_string())
        .arg("2000000");
    let timed::ChildCost {
        seconds,
        cpu_seconds,
        peak_mib,
        stdout,
    } = timed::timed(command, "node")?;
    let triangles = stdout
        .lines()
        .find_map(|l| l.strip_prefix("FINGERPRINT tris="))
        .and_then(|l| l.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .ok_or("its output has no FINGERPRINT tris= line")?;
    Ok(Row {
        tool: format!("BumpMesh ({refine} mm)"),
        seconds,
        cpu_seconds,
        peak_mib,
        triangles,
    })
}

/// What BOSL2's `texture=` is given.
enum BoslTexture {
    /// One of its built-in textures, by name.
    Builtin(String),
    /// A height field: rows of gray levels in `[0, 1]`, the top row first.
    HeightField(GrayImage),
}

/// `image` box-filtered to `side × side` pixels (each the mean of the pixels it covers).
fn box_filter(image: &GrayImage, side: u32) -> GrayImage {
    let (w, h) = (image.columns.max(1), image.rows.max(1));
    let span = |k: u32, n: u32| {
        let (a, b) = (k * n / side, ((k + 1) * n / side).max(k * n / side + 1));
        a..b.min(n)
    };
    let mut gray = Vec::with_capacity((side * side) as usize);
    for j in 0..side {
        for i in 0..side {
            let (mut sum, mut count) = (0u64, 0u64);
            for y in span(j, h) {
                for x in span(i, w) {
                    sum += u64::from(image.gray[(y * w + x) as usize]);
                    count += 1;
                }
            }
            gray.push((sum / count.max(1)) as u16);
        }
    }
    GrayImage {
        columns: side,
        rows: side,
        bits: image.bits,
        gray,
        alpha: None,
    }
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
    })
}
