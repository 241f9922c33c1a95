//! Writes the project's procedural height maps (`tabby::shape::heightmaps`) as gray PNGs:
//! `knurl.png`, `dots.png`, `brick.png` (8 bits) and `noise.png` (16 bits), into the folder
//! given (default: the current one). `examples/knurled-knob/knurl.png` is this program's
//! `knurl.png`:
//!
//! ```sh
//! cargo run --example heightmaps -- examples/knurled-knob knurl
//! ```
//!
//! With names after the folder, only those maps are written.

use std::path::PathBuf;
use tabby::shape::heightmaps::{self, GrayImage};

fn main() {
    let mut args = std::env::args().skip(1);
    let folder = PathBuf::from(args.next().unwrap_or_else(|| ".".to_owned()));
    let wanted: Vec<String> = args.collect();
    let maps: [(&str, GrayImage); 4] = [
        ("knurl", heightmaps::knurl(64, 4)),
        ("dots", heightmaps::dots(128, 4)),
        ("brick", heightmaps::brick(128, 4)),
        ("noise", heightmaps::noise(128, 32, 3, 1)),
    ];
    for (name, image) in maps {
        if !wanted.is_empty() && !wanted.iter().any(|w| w == name) {
            continue;
        }
        let path = folder.join(format!("{name}.png"));
        let bytes = image.encode();
        if let Err(e) = tabby::io::atomic::write(&path, &bytes) {
            eprintln!("heightmaps: {}: {e}", path.display());
            std::process::exit(3);
        }
        println!(
            "{}: {} × {} pixels, {} bits, {} bytes",
            path.display(),
            image.columns,
            image.rows,
            image.bits,
            bytes.len()
        );
    }
}
