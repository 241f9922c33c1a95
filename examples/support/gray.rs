//! Gray images as the comparison benchmark hands them to the other tools: read from any PNG,
//! box-filtered to fewer pixels, or written raw for scripts without a PNG decoder.

use tabby::shape::heightmaps::GrayImage;

/// The PNG `bytes` as an 8-bit gray image (colour channels averaged, alpha dropped).
pub fn to_gray(bytes: &[u8]) -> Result<GrayImage, String> {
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

/// `image` box-filtered to `side × side` pixels (each the mean of the pixels it covers).
pub fn box_filter(image: &GrayImage, side: u32) -> GrayImage {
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

/// `image` as `columns rows\n` and one byte a pixel (8 bits), what the Node and Python
/// scripts read without a PNG decoder.
pub fn raw_gray(image: &GrayImage) -> Vec<u8> {
    let top = (1u32 << image.bits) - 1;
    let mut bytes = format!("{} {}\n", image.columns, image.rows).into_bytes();
    bytes.extend(
        image
            .gray
            .iter()
            .map(|&g| ((u32::from(g) * 255 + top / 2) / top) as u8),
    );
    bytes
}
