//! Any text: the hints reader returns hints or an error with a location, never panics; a
//! unit shape that is not an SVG turns into valid polygons.

#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use tabby::hints::{self, Shape};
use tabby::shape;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match hints::parse(text, Path::new("fuzz.tabby.json")) {
        Err(e) => {
            let at = e.location().expect("a parse error has a location");
            assert!(at.line >= 1 && at.column >= 1);
        }
        Ok(h) => {
            for t in &h.textures {
                if matches!(t.element.shape, Shape::Svg { .. }) {
                    continue;
                }
                let polys = shape::polygons(&t.element.shape, Path::new("."), 0.01)
                    .expect("validated shapes make polygons");
                // Positive, except where a length so small that its square underflows.
                let area = shape::area(&polys);
                assert!(!polys.is_empty() && area.is_finite() && area >= 0.0);
            }
        }
    }
});
