//! PNG encoding, into memory: 8-bit RGB(A) written by hand around fdeflate (rows quantised and
//! Paeth-filtered in bands side by side, then one deflate pass), 16-bit through the image crate.

use super::Output;
use glam::Vec3;
use std::io::Write;

/// An 8-bit RGB or RGBA PNG of `pixels` (premultiplied by `alpha` where given) with the output
/// settings, written by hand around fdeflate (the PNG crate's fast mode): the rows are quantised
/// and Paeth-filtered in bands side by side, one thread per core, before the one deflate pass.
/// The PNG encoder does all three on one thread, the serial tail of every render (figures in
/// docs/performance.md). Each filtered row depends only on its own and the previous row's
/// values, which a band quantises again for its first row.
pub(super) fn encode_png8(
    width: u32,
    height: u32,
    pixels: &[Vec3],
    alpha: Option<&[f32]>,
    output: &Output,
) -> Result<Vec<u8>, String> {
    let (width_px, rows) = (width as usize, height as usize);
    let channels = if alpha.is_some() { 4 } else { 3 };
    let row_bytes = width_px * channels;
    // Each row: its filter type, then the filtered values.
    let stride = row_bytes + 1;
    let mut filtered: Vec<u8> = bytemuck::zeroed_vec(stride * rows);
    let threads = crate::threads::available_threads();
    let band_rows = rows.div_ceil(threads.min(rows / 64).max(1)).max(1);
    let filter_band = |first_row: usize, band: &mut [u8]| {
        let mut previous = vec![0u8; row_bytes];
        let mut current = vec![0u8; row_bytes];
        let row_values = |y: usize, into: &mut [u8]| {
            let span = y * width_px..(y + 1) * width_px;
            output.quantise_into(&pixels[span.clone()], alpha.map(|a| &a[span]), into);
        };
        if first_row > 0 {
            row_values(first_row - 1, &mut previous);
        }
        for (k, out) in band.chunks_exact_mut(stride).enumerate() {
            row_values(first_row + k, &mut current);
            out[0] = PAETH;
            paeth_filter(&current, &previous, channels, &mut out[1..]);
            std::mem::swap(&mut previous, &mut current);
        }
    };
    if rayon::current_thread_index().is_some() {
        // On a thread pool (the command line's): its workers, not threads of their own.
        use rayon::prelude::*;
        filtered
            .par_chunks_mut(band_rows * stride)
            .enumerate()
            .for_each(|(k, band)| filter_band(k * band_rows, band));
    } else {
        std::thread::scope(|scope| {
            let mut bands = filtered.chunks_mut(band_rows * stride).enumerate();
            let first = bands.next();
            for (k, band) in bands {
                scope.spawn(move || filter_band(k * band_rows, band));
            }
            if let Some((_, band)) = first {
                filter_band(0, band);
            }
        });
    }
    let io = |e: std::io::Error| e.to_string();
    let mut compressor = fdeflate::Compressor::new(Vec::new()).map_err(io)?;
    compressor.write_data(&filtered).map_err(io)?;
    let mut compressed = compressor.finish().map_err(io)?;
    if compressed.len() > fdeflate::StoredOnlyCompressor::<()>::compressed_size(filtered.len()) {
        // Noise: fdeflate's fixed codes would make the file larger than the data itself.
        let mut stored =
            fdeflate::StoredOnlyCompressor::new(std::io::Cursor::new(Vec::new())).map_err(io)?;
        stored.write_data(&filtered).map_err(io)?;
        compressed = stored.finish().map_err(io)?.into_inner();
    }
    drop(filtered);
    let mut file: Vec<u8> = Vec::with_capacity(compressed.len() + 64);
    file.extend_from_slice(b"\x89PNG\r\n\x1a\n");
    let mut header = [0u8; 13];
    header[..4].copy_from_slice(&width.to_be_bytes());
    header[4..8].copy_from_slice(&height.to_be_bytes());
    // 8 bits, colour type 2 (RGB) or 6 (RGBA); deflate, adaptive filtering, no interlace.
    header[8..].copy_from_slice(&[8, if alpha.is_some() { 6 } else { 2 }, 0, 0, 0]);
    write_png_chunk(&mut file, b"IHDR", &header).map_err(io)?;
    // IDAT chunks of at most 1 MiB (a chunk's length is limited to 2^31 - 1).
    for part in compressed.chunks(1 << 20) {
        write_png_chunk(&mut file, b"IDAT", part).map_err(io)?;
    }
    if compressed.is_empty() {
        write_png_chunk(&mut file, b"IDAT", &[]).map_err(io)?;
    }
    write_png_chunk(&mut file, b"IEND", &[]).map_err(io)?;
    Ok(file)
}

/// PNG's filter type 4: each byte predicted from its left, upper and upper-left neighbours.
const PAETH: u8 = 4;

/// `row` Paeth-filtered against the row above it (`above`, zeros for the first row) into `out`;
/// `bytes_per_pixel` apart are the left neighbours (PNG spec, section 9.4). Every prediction
/// reads only unfiltered bytes, so the loop has no carried dependency: written with selects
/// rather than branches, it is vectorised (16 bytes a step instead of one).
fn paeth_filter(row: &[u8], above: &[u8], bytes_per_pixel: usize, out: &mut [u8]) {
    let n = row.len().min(above.len()).min(out.len());
    let first = bytes_per_pixel.min(n);
    // Left and upper-left are 0 in the first pixel: the prediction is the byte above.
    for i in 0..first {
        out[i] = row[i].wrapping_sub(above[i]);
    }
    let lefts = &row[..n - first];
    let upper_lefts = &above[..n - first];
    for (((out, &x), &b), (&a, &c)) in out[first..n]
        .iter_mut()
        .zip(&row[first..n])
        .zip(&above[first..n])
        .zip(lefts.iter().zip(upper_lefts))
    {
        let (ia, ib, ic) = (a as i16, b as i16, c as i16);
        // |p - a|, |p - b|, |p - c| for the estimate p = a + b - c.
        let pa = (ib - ic).abs();
        let pb = (ia - ic).abs();
        let pc = (ia + ib - 2 * ic).abs();
        let prediction = if pa <= pb && pa <= pc {
            a
        } else if pb <= pc {
            b
        } else {
            c
        };
        *out = x.wrapping_sub(prediction);
    }
}

/// One PNG chunk: length, type, data, and the CRC of type and data.
fn write_png_chunk(file: &mut impl Write, kind: &[u8; 4], data: &[u8]) -> std::io::Result<()> {
    file.write_all(&(data.len() as u32).to_be_bytes())?;
    file.write_all(kind)?;
    file.write_all(data)?;
    let mut crc = crc32fast::Hasher::new();
    crc.update(kind);
    crc.update(data);
    file.write_all(&crc.finalize().to_be_bytes())
}

/// PNG with fast compression (for renders, writing time matters more than a few percent of file
/// size); `data` holds 3 or 4 channels per pixel, 8 bits each or 16 bits in native byte order.
pub(super) fn encode_png(
    width: u32,
    height: u32,
    data: &[u8],
    alpha: bool,
    sixteen: bool,
) -> Result<Vec<u8>, String> {
    use ::image::codecs::png::{CompressionType, FilterType, PngEncoder};
    use ::image::{ExtendedColorType, ImageEncoder};
    let mut bytes = Vec::new();
    let color = match (sixteen, alpha) {
        (true, true) => ExtendedColorType::Rgba16,
        (true, false) => ExtendedColorType::Rgb16,
        (false, true) => ExtendedColorType::Rgba8,
        (false, false) => ExtendedColorType::Rgb8,
    };
    // Every row filtered with Paeth: a sixth fewer instructions to write than Adaptive (which
    // tries every filter on every row) for files of the same size; Up is cheaper still but makes
    // PNGs 5-30% larger on the SPD (docs/performance.md).
    PngEncoder::new_with_quality(&mut bytes, CompressionType::Fast, FilterType::Paeth)
        .write_image(data, width, height, color)
        .map_err(|e| e.to_string())?;
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::{write_image, Encoding};

    #[test]
    fn paeth_filter_matches_the_specification() {
        // PNG spec 9.4 as written there, one byte at a time, branches and all.
        fn reference(row: &[u8], above: &[u8], bpp: usize) -> Vec<u8> {
            (0..row.len())
                .map(|i| {
                    let a = if i >= bpp { row[i - bpp] as i32 } else { 0 };
                    let b = above[i] as i32;
                    let c = if i >= bpp { above[i - bpp] as i32 } else { 0 };
                    let p = a + b - c;
                    let (pa, pb, pc) = ((p - a).abs(), (p - b).abs(), (p - c).abs());
                    let predicted = if pa <= pb && pa <= pc {
                        a
                    } else if pb <= pc {
                        b
                    } else {
                        c
                    };
                    row[i].wrapping_sub(predicted as u8)
                })
                .collect()
        }
        let mut rng = crate::rng::Rng::new(5, 9);
        for (len, bpp) in [
            (0usize, 3usize),
            (2, 3),
            (3, 3),
            (31, 3),
            (300, 3),
            (64, 4),
            (257, 4),
        ] {
            // Random bytes, and runs of equal and extreme values where the ties fall.
            let byte = |rng: &mut crate::rng::Rng, k: usize| match k % 3 {
                0 => (rng.next_f32() * 256.0) as u8,
                1 => [0u8, 255, 128][(rng.next_f32() * 3.0) as usize % 3],
                _ => 7,
            };
            let row: Vec<u8> = (0..len).map(|k| byte(&mut rng, k / 5)).collect();
            let above: Vec<u8> = (0..len).map(|k| byte(&mut rng, k / 7 + 1)).collect();
            let mut out = vec![0u8; len];
            paeth_filter(&row, &above, bpp, &mut out);
            assert_eq!(
                out,
                reference(&row, &above, bpp),
                "{len} bytes, {bpp} a pixel"
            );
        }
    }

    #[test]
    fn png8_files_decode_to_the_quantised_values() {
        // The PNG decoder of the image crate reads what write_png8 wrote: smooth images (which
        // compress), noise (stored without compression), RGB and RGBA, sizes that leave one band
        // or several of unequal height, with and without the tone curve.
        let dir = std::env::temp_dir().join(format!("lucent-png8-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut rng = crate::rng::Rng::new(5, 1);
        for (case, &(width, height)) in [(1, 1), (3, 7), (64, 130), (257, 129), (512, 300)]
            .iter()
            .enumerate()
        {
            let count = (width * height) as usize;
            let noise = case % 2 == 1;
            let pixels: Vec<Vec3> = (0..count)
                .map(|i| {
                    if noise {
                        Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 1.2
                    } else {
                        let (x, y) = ((i as u32 % width) as f32, (i as u32 / width) as f32);
                        Vec3::new(x / width as f32, y / height as f32, 0.5)
                    }
                })
                .collect();
            let alpha: Vec<f32> = (0..count).map(|i| (i % 5) as f32 / 4.0).collect();
            for (with_alpha, encoding) in [(false, Encoding::Linear), (true, Encoding::Srgb)] {
                let output = Output {
                    alpha: with_alpha,
                    encoding,
                    ..Output::default()
                };
                let path = dir.join(format!("t{case}{with_alpha}.png"));
                let given_alpha = with_alpha.then_some(&alpha[..]);
                write_image(&path, width, height, &pixels, given_alpha, &output).unwrap();
                let decoded = ::image::open(&path).unwrap();
                assert_eq!((decoded.width(), decoded.height()), (width, height));
                let expected: Vec<u8> = output.quantised(&pixels, given_alpha);
                let values = if with_alpha {
                    decoded.to_rgba8().into_raw()
                } else {
                    decoded.to_rgb8().into_raw()
                };
                assert_eq!(values, expected, "{width} x {height}, alpha {with_alpha}");
            }
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
