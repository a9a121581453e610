//! Image output: PNG (8 or 16 bits), binary PPM (8 or 16 bits) and OpenEXR (half or 32-bit float,
//! linear), chosen by the file extension. Writing is atomic: the data goes to a temporary file
//! beside the target, which is renamed over it only once complete, so a failed render never leaves
//! a partial file.
//!
//! Pixels are linear radiance all through the renderer; only here do they become display values.
//! For PNG and PPM: multiply by 2^exposure, tone-map (clamp, Reinhard or ACES-fitted), encode
//! (linear, i.e. gamma 1, the SPD look and the default; sRGB; or a power 1/gamma) and quantise.
//! EXR gets the exposure only and stays linear. With `alpha`, PNG gets straight RGBA and EXR
//! premultiplied RGBA; the film is premultiplied (eye rays that miss add nothing). Scene syntax:
//! `image: { encoding: srgb, exposure: 0.5, tonemap: aces, bit_depth: 16, exr: half, alpha: true }`.

use crate::film::Film;
use glam::Vec3;
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    #[error("{path}: unsupported output format '{extension}': expected .png, .ppm or .exr")]
    Format { path: PathBuf, extension: String },
    #[error("{path}: {message}")]
    Write { path: PathBuf, message: String },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Png,
    Ppm,
    Exr,
}

impl Format {
    pub fn from_path(path: &Path) -> Result<Format, ImageError> {
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        match extension.as_str() {
            "png" => Ok(Format::Png),
            "ppm" => Ok(Format::Ppm),
            "exr" => Ok(Format::Exr),
            _ => Err(ImageError::Format {
                path: path.to_path_buf(),
                extension,
            }),
        }
    }
}

/// How linear values become display values (PNG and PPM).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Encoding {
    /// Values written as computed: gamma 1, the SPD look.
    Linear,
    /// The sRGB transfer curve (IEC 61966-2-1).
    Srgb,
    /// value^(1 / gamma).
    Gamma(f32),
}

/// The curve that maps radiance (after exposure) into [0, 1].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ToneMap {
    Clamp,
    /// L / (1 + L) on the Rec. 709 luminance, the colour scaled with it (hue kept).
    Reinhard,
    /// Narkowicz's fit of the ACES filmic curve, per channel.
    Aces,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExrPrecision {
    Half,
    Float,
}

/// How the film is written.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Output {
    pub encoding: Encoding,
    /// In stops: pixels are multiplied by 2^exposure.
    pub exposure: f32,
    pub tone_map: ToneMap,
    /// 8 or 16 bits per channel for PNG and PPM.
    pub bit_depth: u8,
    pub exr: ExrPrecision,
    /// Write an alpha channel (PNG, EXR): the fraction of eye samples that hit something.
    pub alpha: bool,
}

impl Default for Output {
    /// Today's look: gamma 1, clamped, 8 bits, float EXR, no alpha.
    fn default() -> Self {
        Output {
            encoding: Encoding::Linear,
            exposure: 0.0,
            tone_map: ToneMap::Clamp,
            bit_depth: 8,
            exr: ExrPrecision::Float,
            alpha: false,
        }
    }
}

/// sRGB encoding of a linear value in [0, 1].
#[inline]
pub fn srgb_encode(linear: f32) -> f32 {
    if linear <= 0.003_130_8 {
        12.92 * linear
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    }
}

/// Linear value of an sRGB-encoded value in [0, 1].
#[inline]
pub fn srgb_decode(encoded: f32) -> f32 {
    if encoded <= 0.040_45 {
        encoded / 12.92
    } else {
        ((encoded + 0.055) / 1.055).powf(2.4)
    }
}

impl ToneMap {
    #[inline]
    pub fn apply(self, c: Vec3) -> Vec3 {
        match self {
            ToneMap::Clamp => c,
            ToneMap::Reinhard => {
                let luminance = c.dot(Vec3::new(0.2126, 0.7152, 0.0722));
                if luminance > 0.0 {
                    c / (1.0 + luminance)
                } else {
                    c
                }
            }
            ToneMap::Aces => {
                let c = c.max(Vec3::ZERO);
                (c * (c * 2.51 + 0.03)) / (c * (c * 2.43 + 0.59) + 0.14)
            }
        }
    }
}

impl Output {
    /// Display value in [0, 1] of one linear pixel (straight, not premultiplied), per channel.
    #[inline]
    pub fn display(&self, linear: Vec3) -> [f32; 3] {
        let exposed = if self.exposure == 0.0 {
            linear
        } else {
            linear * self.exposure.exp2()
        };
        let mapped = self.tone_map.apply(exposed);
        let encode = |v: f32| {
            let v = v.clamp(0.0, 1.0);
            match self.encoding {
                Encoding::Linear => v,
                Encoding::Srgb => srgb_encode(v),
                Encoding::Gamma(gamma) => v.powf(1.0 / gamma),
            }
        };
        [encode(mapped.x), encode(mapped.y), encode(mapped.z)]
    }

    /// Display values quantised to `bit_depth` bits, RGB or RGBA, one `T` per channel (u8 for
    /// 8-bit files, so no 16-bit copy of the image is made on the way).
    fn quantised<T: Level>(&self, pixels: &[Vec3], alpha: Option<&[f32]>) -> Vec<T> {
        let channels = if alpha.is_some() { 4 } else { 3 };
        let mut out = vec![T::default(); pixels.len() * channels];
        self.quantise_into(pixels, alpha, &mut out);
        out
    }

    /// As [`Output::quantised`], into `out` (3 or 4 values per pixel).
    fn quantise_into<T: Level>(&self, pixels: &[Vec3], alpha: Option<&[f32]>, out: &mut [T]) {
        let max = if self.bit_depth == 16 { 65535.0 } else { 255.0 };
        // Display values are clamped to [0, 1], so the level fits T (NaN becomes 0).
        let quantise = |v: f32| T::from_level((v * max + 0.5) as u32);
        let plain = alpha.is_none()
            && self.exposure == 0.0
            && self.tone_map == ToneMap::Clamp
            && self.encoding == Encoding::Linear;
        if plain {
            return quantise_clamped(pixels, max, out);
        }
        let channels = if alpha.is_some() { 4 } else { 3 };
        for (i, (&p, values)) in pixels
            .iter()
            .zip(out.chunks_exact_mut(channels))
            .enumerate()
        {
            let a = alpha.map(|a| a[i]);
            // The film is premultiplied: PNG wants the straight colour.
            let straight = match a {
                Some(a) if a > 0.0 => p / a,
                _ => p,
            };
            let [r, g, b] = self.display(straight);
            values[..3].copy_from_slice(&[quantise(r), quantise(g), quantise(b)]);
            if let Some(a) = a {
                values[3] = quantise(a.clamp(0.0, 1.0));
            }
        }
    }
}

/// An image file's channel type: u8 for 8-bit files, u16 for 16-bit ones.
trait Level: Copy + Default {
    /// The channel holding `level`, which the caller keeps within the type's range.
    fn from_level(level: u32) -> Self;
}

impl Level for u8 {
    #[inline]
    fn from_level(level: u32) -> u8 {
        level as u8
    }
}

impl Level for u16 {
    #[inline]
    fn from_level(level: u32) -> u16 {
        level as u16
    }
}

/// `(v.clamp(0, 1) * max + 0.5)` truncated, for every channel of `pixels`, RGB: the default look
/// (every NFF render), the same arithmetic as [`Output::display`] without its per-pixel dispatch,
/// four channels at a time (the per-pixel path was a sixth of tetra's instructions at 512 x 512).
fn quantise_clamped<T: Level>(pixels: &[Vec3], max: f32, out: &mut [T]) {
    let quantise = |v: f32| T::from_level((v.clamp(0.0, 1.0) * max + 0.5) as u32);
    let groups = pixels.chunks_exact(4);
    let rest = groups.remainder();
    let (grouped_out, rest_out) = out.split_at_mut(pixels.len() / 4 * 12);
    for (group, values) in groups.zip(grouped_out.chunks_exact_mut(12)) {
        let lanes = [
            group[0].x, group[0].y, group[0].z, group[1].x, group[1].y, group[1].z, //
            group[2].x, group[2].y, group[2].z, group[3].x, group[3].y, group[3].z,
        ];
        for (four, values) in lanes.chunks_exact(4).zip(values.chunks_exact_mut(4)) {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: SSE and SSE2 are part of the x86_64 baseline; the load reads four f32s of
            // `four`, which has exactly four.
            unsafe {
                use std::arch::x86_64::*;
                let v = _mm_loadu_ps(four.as_ptr());
                // maxps returns its second operand when the first is NaN: NaN -> 0, as the
                // scalar cast turns NaN into 0; -0.0 becomes +0.0, which quantises the same.
                let clamped = _mm_min_ps(_mm_max_ps(v, _mm_setzero_ps()), _mm_set1_ps(1.0));
                let scaled = _mm_add_ps(_mm_mul_ps(clamped, _mm_set1_ps(max)), _mm_set1_ps(0.5));
                // In [0.5, max + 0.5]: truncation is exact, no saturation needed.
                let mut integers = [0i32; 4];
                _mm_storeu_si128(integers.as_mut_ptr().cast(), _mm_cvttps_epi32(scaled));
                for (value, integer) in values.iter_mut().zip(integers) {
                    *value = T::from_level(integer as u32);
                }
            }
            #[cfg(not(target_arch = "x86_64"))]
            for (value, &v) in values.iter_mut().zip(four) {
                *value = quantise(v);
            }
        }
    }
    for (values, p) in rest_out.chunks_exact_mut(3).zip(rest) {
        values[0] = quantise(p.x);
        values[1] = quantise(p.y);
        values[2] = quantise(p.z);
    }
}

/// 8-bit value of a linear channel written as computed (gamma 1, the SPD look), clamped.
#[inline]
pub fn to_byte(value: f32) -> u8 {
    (value.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

fn temporary_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Writes with `write` to a temporary file, then renames it to `path` (atomic: a reader or a
/// crash never sees a partial file; no fsync, since durability across power loss is not the goal).
fn atomically(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), ImageError> {
    let temporary = temporary_path(path);
    let result = write(&temporary)
        .and_then(|()| std::fs::rename(&temporary, path).map_err(|e| e.to_string()));
    if let Err(message) = result {
        let _ = std::fs::remove_file(&temporary);
        return Err(ImageError::Write {
            path: path.to_path_buf(),
            message,
        });
    }
    Ok(())
}

/// An 8-bit RGB or RGBA PNG of `pixels` (premultiplied by `alpha` where given) with the output
/// settings, written by hand around fdeflate (the PNG crate's fast mode): the rows are quantised
/// and Paeth-filtered in bands side by side, one thread per core, before the one deflate pass.
/// The PNG encoder does all three on one thread, and they were the serial tail of every render
/// (tetra: 2.4 ms of 26). Each filtered row depends only on its own and the previous row's
/// values, which a band quantises again for its first row.
fn write_png8(
    path: &Path,
    width: u32,
    height: u32,
    pixels: &[Vec3],
    alpha: Option<&[f32]>,
    output: &Output,
) -> Result<(), String> {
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
    let mut file = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
    file.write_all(b"\x89PNG\r\n\x1a\n").map_err(io)?;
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
    file.into_inner().map(drop).map_err(|e| e.to_string())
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
fn write_png(
    path: &Path,
    width: u32,
    height: u32,
    data: &[u8],
    alpha: bool,
    sixteen: bool,
) -> Result<(), String> {
    use ::image::codecs::png::{CompressionType, FilterType, PngEncoder};
    use ::image::{ExtendedColorType, ImageEncoder};
    let file = std::fs::File::create(path).map_err(|e| e.to_string())?;
    let mut writer = std::io::BufWriter::new(file);
    let color = match (sixteen, alpha) {
        (true, true) => ExtendedColorType::Rgba16,
        (true, false) => ExtendedColorType::Rgb16,
        (false, true) => ExtendedColorType::Rgba8,
        (false, false) => ExtendedColorType::Rgb8,
    };
    // Every row filtered with Paeth: a sixth fewer instructions to write than Adaptive (which
    // tries every filter on every row) for files of the same size; Up is cheaper still but makes
    // PNGs 5-30% larger on the SPD (docs/performance.md).
    PngEncoder::new_with_quality(&mut writer, CompressionType::Fast, FilterType::Paeth)
        .write_image(data, width, height, color)
        .map_err(|e| e.to_string())?;
    writer.into_inner().map(drop).map_err(|e| e.to_string())
}

/// Binary PPM: 8 bits, or 16 bits big-endian (maxval 65535); no alpha. `data` as for PNG.
fn write_ppm(
    path: &Path,
    width: u32,
    height: u32,
    data: &[u8],
    sixteen: bool,
) -> Result<(), String> {
    let mut file = std::io::BufWriter::new(std::fs::File::create(path).map_err(|e| e.to_string())?);
    let max = if sixteen { 65535 } else { 255 };
    write!(file, "P6\n{width} {height}\n{max}\n").map_err(|e| e.to_string())?;
    file.write_all(data).map_err(|e| e.to_string())?;
    file.into_inner().map(drop).map_err(|e| e.to_string())
}

/// Linear EXR, half or float, RGB or premultiplied RGBA, after the exposure.
fn write_exr(
    path: &Path,
    width: u32,
    height: u32,
    pixels: &[Vec3],
    alpha: Option<&[f32]>,
    output: &Output,
) -> Result<(), String> {
    use exr::prelude::*;
    let scale = output.exposure.exp2();
    let channel = |name: &str, value: &dyn Fn(usize) -> f32| {
        let values = (0..pixels.len()).map(value);
        let samples = match output.exr {
            ExrPrecision::Float => FlatSamples::F32(values.collect()),
            ExrPrecision::Half => FlatSamples::F16(values.map(f16::from_f32).collect()),
        };
        AnyChannel::new(name, samples)
    };
    let mut list = smallvec::smallvec![
        channel("R", &|i| pixels[i].x * scale),
        channel("G", &|i| pixels[i].y * scale),
        channel("B", &|i| pixels[i].z * scale),
    ];
    if let Some(alpha) = alpha {
        list.push(channel("A", &|i| alpha[i]));
    }
    let image = Image::from_channels((width as usize, height as usize), AnyChannels::sort(list));
    image.write().to_file(path).map_err(|e| e.to_string())
}

/// Writes RGB pixels in the format the extension names, linear and clamped (gamma 1): for the
/// AOVs and callers without output settings.
pub fn write_rgb(path: &Path, width: u32, height: u32, pixels: &[Vec3]) -> Result<(), ImageError> {
    write_image(path, width, height, pixels, None, &Output::default())
}

/// Writes pixels (premultiplied by `alpha` where given) with the output settings; the alpha
/// channel is written when `output.alpha` is set and `alpha` given (PPM has none).
pub fn write_image(
    path: &Path,
    width: u32,
    height: u32,
    pixels: &[Vec3],
    alpha: Option<&[f32]>,
    output: &Output,
) -> Result<(), ImageError> {
    let format = Format::from_path(path)?;
    let alpha = alpha.filter(|_| output.alpha);
    let sixteen = output.bit_depth == 16;
    // PNG wants 16-bit samples in native byte order (the encoder swaps them), PPM big-endian.
    let bytes = |alpha: Option<&[f32]>, to_bytes: fn(u16) -> [u8; 2]| -> Vec<u8> {
        if sixteen {
            let values: Vec<u16> = output.quantised(pixels, alpha);
            values.into_iter().flat_map(to_bytes).collect()
        } else {
            output.quantised(pixels, alpha)
        }
    };
    atomically(path, |temporary| match format {
        Format::Png if !sixteen => write_png8(temporary, width, height, pixels, alpha, output),
        Format::Png => write_png(
            temporary,
            width,
            height,
            &bytes(alpha, u16::to_ne_bytes),
            alpha.is_some(),
            sixteen,
        ),
        Format::Ppm => write_ppm(
            temporary,
            width,
            height,
            &bytes(None, u16::to_be_bytes),
            sixteen,
        ),
        Format::Exr => write_exr(temporary, width, height, pixels, alpha, output),
    })
}

/// Writes one 32-bit float channel (named `channel`) to an EXR file.
pub fn write_exr_channel(
    path: &Path,
    width: u32,
    height: u32,
    channel: &str,
    values: &[f32],
) -> Result<(), ImageError> {
    use exr::prelude::*;
    atomically(path, |temporary| {
        let channels = AnyChannels::sort(smallvec::smallvec![AnyChannel::new(
            channel,
            FlatSamples::F32(values.to_vec())
        )]);
        let image = Image::from_channels((width as usize, height as usize), channels);
        image.write().to_file(temporary).map_err(|e| e.to_string())
    })
}

/// Writes an EXR of the given channels (sorted by name, as EXR wants) with extra header
/// attributes (metadata such as a partial render's place in the image).
pub fn write_exr_with_attributes(
    path: &Path,
    width: u32,
    height: u32,
    channels: Vec<exr::prelude::AnyChannel<exr::prelude::FlatSamples>>,
    attributes: Vec<(&str, exr::prelude::AttributeValue)>,
) -> Result<(), ImageError> {
    use exr::prelude::*;
    atomically(path, |temporary| {
        let list = AnyChannels::sort(channels.into_iter().collect());
        let mut layer = Layer::new(
            (width as usize, height as usize),
            LayerAttributes::default(),
            exr::prelude::Encoding::FAST_LOSSLESS,
            list,
        );
        for (name, value) in attributes {
            layer
                .attributes
                .other
                .insert(Text::from_slice_unchecked(name.as_bytes()), value);
        }
        Image::from_layer(layer)
            .write()
            .to_file(temporary)
            .map_err(|e| e.to_string())
    })
}

/// Writes `data` so that a crash or power loss leaves either the old file or the new one:
/// a temporary file beside it, flushed to disk, renamed over it, and the directory flushed.
pub fn write_durably(path: &Path, data: &[u8]) -> Result<(), ImageError> {
    atomically(path, |temporary| {
        let mut file = std::fs::File::create(temporary).map_err(|e| e.to_string())?;
        file.write_all(data).map_err(|e| e.to_string())?;
        file.sync_all().map_err(|e| e.to_string())
    })?;
    // The rename itself is durable once the directory is flushed (not possible everywhere).
    let directory = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if let Ok(dir) = std::fs::File::open(directory) {
        let _ = dir.sync_all();
    }
    Ok(())
}

/// `OUT` = `dir/stem.ext` gives `dir/stem.<aov>.exr`.
pub fn aov_path(out: &Path, aov: &str) -> PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "lucent".into());
    out.with_file_name(format!("{stem}.{aov}.exr"))
}

/// Writes the film's image with the output settings, and each AOV it recorded.
pub fn write_film(out: &Path, film: &Film, output: &Output) -> Result<Vec<PathBuf>, ImageError> {
    let (w, h) = (film.width, film.height);
    let mut written = Vec::new();
    // Check every name first so nothing is written when one is bad.
    Format::from_path(out)?;
    // A film without coverage is written opaque.
    let alpha = (!film.alpha.is_empty()).then_some(&film.alpha[..]);
    write_image(out, w, h, &film.pixels, alpha, output)?;
    written.push(out.to_path_buf());
    if film.aovs.depth {
        let p = aov_path(out, "depth");
        write_exr_channel(&p, w, h, "Z", &film.depth)?;
        written.push(p);
    }
    if film.aovs.normal {
        let p = aov_path(out, "normal");
        write_rgb(&p, w, h, &film.normal)?;
        written.push(p);
    }
    if film.aovs.albedo {
        let p = aov_path(out, "albedo");
        write_rgb(&p, w, h, &film.albedo)?;
        written.push(p);
    }
    if film.aovs.id {
        let p = aov_path(out, "id");
        write_exr_channel(&p, w, h, "Y", &film.id)?;
        written.push(p);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn byte_conversion_rounds_and_clamps() {
        assert_eq!(to_byte(0.0), 0);
        assert_eq!(to_byte(1.0), 255);
        assert_eq!(to_byte(2.0), 255);
        assert_eq!(to_byte(-1.0), 0);
        assert_eq!(to_byte(0.5), 128);
        assert_eq!(to_byte(f32::NAN), 0);
    }

    #[test]
    fn srgb_known_values_and_inverse() {
        // IEC 61966-2-1: 0.5 linear encodes to 0.735357, 18% grey to 0.461356; the linear
        // segment ends at 0.0031308 -> 0.04045.
        assert!((srgb_encode(0.5) - 0.735_357).abs() < 1e-5);
        assert!((srgb_encode(0.18) - 0.461_356).abs() < 1e-5);
        assert!((srgb_encode(0.003_130_8) - 0.040_45).abs() < 1e-5);
        assert_eq!(srgb_encode(0.0), 0.0);
        assert!((srgb_encode(1.0) - 1.0).abs() < 1e-6);
        assert!((srgb_decode(0.735_357) - 0.5).abs() < 1e-5);
        for i in 0..=100 {
            let x = i as f32 / 100.0;
            assert!((srgb_decode(srgb_encode(x)) - x).abs() < 1e-5, "{x}");
        }
    }

    #[test]
    fn exposure_tone_maps_and_gamma() {
        let output = |tone_map, exposure, encoding| Output {
            tone_map,
            exposure,
            encoding,
            ..Output::default()
        };
        // One stop doubles; clamping then caps at 1.
        let d = output(ToneMap::Clamp, 1.0, Encoding::Linear).display(Vec3::new(0.25, 0.6, 2.0));
        assert_eq!(d, [0.5, 1.0, 1.0]);
        // Reinhard on a grey of luminance 1 halves it; luminance 3 gives 3 / 4.
        let r = output(ToneMap::Reinhard, 0.0, Encoding::Linear);
        assert!((r.display(Vec3::ONE)[0] - 0.5).abs() < 1e-6);
        assert!((r.display(Vec3::splat(3.0))[1] - 0.75).abs() < 1e-6);
        // ACES fit: 0 stays 0, 1 gives 2.54 / 3.16, large values approach 2.51 / 2.43 (clamped).
        let a = output(ToneMap::Aces, 0.0, Encoding::Linear);
        assert_eq!(a.display(Vec3::ZERO), [0.0; 3]);
        assert!((a.display(Vec3::ONE)[0] - 2.54 / 3.16).abs() < 1e-6);
        assert_eq!(a.display(Vec3::splat(1e4))[0], 1.0);
        // Gamma 2 is a square root.
        let g = output(ToneMap::Clamp, 0.0, Encoding::Gamma(2.0));
        assert!((g.display(Vec3::splat(0.25))[2] - 0.5).abs() < 1e-6);
        // The default is gamma 1, as before: the same bytes as to_byte.
        let q: Vec<u8> = Output::default().quantised(&[Vec3::new(0.5, 0.2, 1.5)], None);
        assert_eq!(q, vec![128, 51, 255]);
    }

    #[test]
    fn clamped_fast_path_matches_the_general_display_path() {
        // Rounding boundaries, signed zeros, NaN and infinities, then seeded random values; every
        // length up to 9 pixels so that the groups of four and the remainder are both exercised.
        let mut values = vec![
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            -0.0,
            0.0,
            1.0,
            -1.0,
            2.0,
            0.5,
            0.5 / 255.0,
            1.5 / 255.0,
            254.5 / 255.0,
            1.0 - f32::EPSILON,
            f32::MIN_POSITIVE,
        ];
        let mut rng = crate::rng::Rng::new(9, 0);
        values.extend((0..400).map(|_| rng.next_f32() * 2.0 - 0.5));
        for bit_depth in [8, 16] {
            let output = Output {
                bit_depth,
                ..Output::default()
            };
            let max = if bit_depth == 16 { 65535.0 } else { 255.0 };
            for length in 0..=9 {
                for start in (0..values.len() - 3 * length).step_by(7) {
                    let pixels: Vec<Vec3> = values[start..start + 3 * length]
                        .chunks_exact(3)
                        .map(Vec3::from_slice)
                        .collect();
                    let expected: Vec<u16> = pixels
                        .iter()
                        .flat_map(|&p| output.display(p))
                        .map(|v| (v * max + 0.5) as u16)
                        .collect();
                    let sixteen: Vec<u16> = output.quantised(&pixels, None);
                    assert_eq!(sixteen, expected, "{pixels:?}");
                    if bit_depth == 8 {
                        // The 8-bit files' own type: the same levels.
                        let eight: Vec<u8> = output.quantised(&pixels, None);
                        let widened: Vec<u16> = eight.into_iter().map(u16::from).collect();
                        assert_eq!(widened, expected, "{pixels:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn straight_alpha_for_png_from_the_premultiplied_film() {
        let o = Output {
            alpha: true,
            ..Output::default()
        };
        // Half covered by a colour 0.8: the film holds 0.4, PNG the straight 0.8 and alpha 0.5.
        let q: Vec<u8> = o.quantised(&[Vec3::splat(0.4), Vec3::ZERO], Some(&[0.5, 0.0]));
        assert_eq!(q, vec![204, 204, 204, 128, 0, 0, 0, 0]);
    }

    #[test]
    fn formats_by_extension_and_aov_names() {
        assert_eq!(Format::from_path(Path::new("a.PNG")).unwrap(), Format::Png);
        assert_eq!(Format::from_path(Path::new("a.exr")).unwrap(), Format::Exr);
        assert!(Format::from_path(Path::new("a.jpg")).is_err());
        assert_eq!(
            aov_path(Path::new("out/x.png"), "depth"),
            PathBuf::from("out/x.depth.exr")
        );
    }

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

    #[test]
    fn ppm_round_trip_and_no_temporary_left() {
        let dir = std::env::temp_dir().join(format!("lucent-image-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.ppm");
        write_rgb(&path, 2, 1, &[Vec3::new(1.0, 0.0, 0.5), Vec3::ONE]).unwrap();
        let data = std::fs::read(&path).unwrap();
        assert_eq!(&data[..11], b"P6\n2 1\n255\n");
        assert_eq!(&data[11..], &[255, 0, 128, 255, 255, 255]);
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        // A bad target directory fails without leaving anything behind.
        assert!(write_rgb(&dir.join("missing/t.png"), 1, 1, &[Vec3::ONE]).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
