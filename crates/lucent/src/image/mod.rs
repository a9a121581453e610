//! Image output: PNG (8 or 16 bits), binary PPM (8 or 16 bits) and OpenEXR (half or 32-bit float,
//! linear), chosen by the file extension. Images are encoded into memory ([`encode`],
//! [`encode_png`]; the encoders are in [`png`] and [`exr`]) and written atomically
//! ([`crate::io::write_atomically`]: a temporary file beside the target, renamed over it only
//! once complete), so a failed render never leaves a partial file.
//!
//! Pixels are linear radiance all through the renderer; only here do they become display values.
//! For PNG and PPM: multiply by 2^exposure, tone-map (clamp, Reinhard or ACES-fitted), encode
//! (linear, i.e. gamma 1, the SPD look and the default; sRGB; or a power 1/gamma) and quantise.
//! EXR gets the exposure only and stays linear. With `alpha`, PNG gets straight RGBA and EXR
//! premultiplied RGBA; the film is premultiplied (eye rays that miss add nothing). Scene syntax:
//! `image: { encoding: srgb, exposure: 0.5, tonemap: aces, bit_depth: 16, exr: half, alpha: true }`.

mod exr;
mod png;

pub use exr::encode_exr_with_attributes;

use crate::film::Film;
use glam::Vec3;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    #[error("{path}: unsupported output format '{extension}': expected .png, .ppm or .exr")]
    Format { path: PathBuf, extension: String },
    #[error("{path}: {message}")]
    Write { path: PathBuf, message: String },
    #[error("{path}: cannot be written: {message}")]
    Unwritable { path: PathBuf, message: String },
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

/// Parses one of `names` (each with its value), or says what was expected, naming `what`.
fn one_of<T: Copy>(what: &str, text: &str, names: &[(&str, T)]) -> Result<T, String> {
    names
        .iter()
        .find(|(name, _)| *name == text)
        .map(|&(_, value)| value)
        .ok_or_else(|| {
            let list: Vec<&str> = names.iter().map(|(name, _)| *name).collect();
            let expected = match list.split_last() {
                Some((last, [])) => last.to_string(),
                Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
                None => String::new(),
            };
            format!("unknown {what} '{text}': expected {expected}")
        })
}

impl std::str::FromStr for Encoding {
    type Err = String;

    /// `linear` or `srgb` (a gamma is a number of its own: [`Encoding::Gamma`]).
    fn from_str(text: &str) -> Result<Encoding, String> {
        one_of(
            "encoding",
            text,
            &[("linear", Encoding::Linear), ("srgb", Encoding::Srgb)],
        )
    }
}

impl std::str::FromStr for ToneMap {
    type Err = String;

    /// `clamp`, `reinhard` or `aces`.
    fn from_str(text: &str) -> Result<ToneMap, String> {
        one_of(
            "tone map",
            text,
            &[
                ("clamp", ToneMap::Clamp),
                ("reinhard", ToneMap::Reinhard),
                ("aces", ToneMap::Aces),
            ],
        )
    }
}

impl std::str::FromStr for ExrPrecision {
    type Err = String;

    /// `half` or `float`.
    fn from_str(text: &str) -> Result<ExrPrecision, String> {
        one_of(
            "EXR type",
            text,
            &[("half", ExrPrecision::Half), ("float", ExrPrecision::Float)],
        )
    }
}

/// Bits per channel of PNG and PPM files: `8` or `16`.
pub fn parse_bit_depth(text: &str) -> Result<u8, String> {
    match text {
        "8" => Ok(8),
        "16" => Ok(16),
        _ => Err(format!("expected 8 or 16, found {text}")),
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
    pub(crate) fn quantised<T: Level>(&self, pixels: &[Vec3], alpha: Option<&[f32]>) -> Vec<T> {
        let channels = if alpha.is_some() { 4 } else { 3 };
        let mut out = vec![T::default(); pixels.len() * channels];
        self.quantise_into(pixels, alpha, &mut out);
        out
    }

    /// As [`Output::quantised`], into `out` (3 or 4 values per pixel).
    pub(crate) fn quantise_into<T: Level>(
        &self,
        pixels: &[Vec3],
        alpha: Option<&[f32]>,
        out: &mut [T],
    ) {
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
pub(crate) trait Level: Copy + Default {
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
/// four channels at a time (the per-pixel path was much of a small render's instructions).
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
    let bytes = encode(format, width, height, pixels, alpha, output).map_err(|message| {
        ImageError::Write {
            path: path.to_path_buf(),
            message,
        }
    })?;
    write_atomically(path, &bytes)
}

/// The file of `format` holding pixels (premultiplied by `alpha` where given) with the output
/// settings, in memory; the alpha channel is written when `output.alpha` is set and `alpha`
/// given (PPM has none).
pub fn encode(
    format: Format,
    width: u32,
    height: u32,
    pixels: &[Vec3],
    alpha: Option<&[f32]>,
    output: &Output,
) -> Result<Vec<u8>, String> {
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
    match format {
        Format::Png if !sixteen => png::encode_png8(width, height, pixels, alpha, output),
        Format::Png => png::encode_png(
            width,
            height,
            &bytes(alpha, u16::to_ne_bytes),
            alpha.is_some(),
            sixteen,
        ),
        Format::Ppm => Ok(encode_ppm(
            width,
            height,
            &bytes(None, u16::to_be_bytes),
            sixteen,
        )),
        Format::Exr => exr::encode_exr(width, height, pixels, alpha, output),
    }
}

/// An 8-bit PNG of the film's pixels with the output settings (alpha when the film has
/// coverage and the settings ask for it), in memory: the Python module's and the preview's.
pub fn encode_png(film: &Film, output: &Output) -> Result<Vec<u8>, String> {
    let alpha = (!film.alpha.is_empty()).then_some(&film.alpha[..]);
    encode(
        Format::Png,
        film.width,
        film.height,
        &film.pixels,
        alpha,
        output,
    )
}

/// Writes `bytes` to `path` atomically, naming the path in the error.
fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), ImageError> {
    crate::io::write_atomically(path, bytes).map_err(|e| ImageError::Write {
        path: path.to_path_buf(),
        message: crate::io::io_message(&e),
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
    let bytes = exr::encode_exr_channel(width, height, channel, values).map_err(|message| {
        ImageError::Write {
            path: path.to_path_buf(),
            message,
        }
    })?;
    write_atomically(path, &bytes)
}

/// Writes `data` so that a crash or power loss leaves either the old file or the new one
/// ([`crate::io::write_durably`]), naming the path in the error.
pub fn write_durably(path: &Path, data: &[u8]) -> Result<(), ImageError> {
    crate::io::write_durably(path, data).map_err(|e| ImageError::Write {
        path: path.to_path_buf(),
        message: crate::io::io_message(&e),
    })
}

/// Checks an image output before any long work: its format is known from the extension and the
/// file can be written there ([`crate::io::check_writable`]).
pub fn check_output(path: &Path) -> Result<Format, ImageError> {
    let format = Format::from_path(path)?;
    crate::io::check_writable(path).map_err(|message| ImageError::Unwritable {
        path: path.to_path_buf(),
        message,
    })?;
    Ok(format)
}

/// The files [`write_film`] writes for `out` with `aovs`: the image, then each AOV's.
pub fn film_paths(out: &Path, aovs: crate::film::AovSet) -> Vec<PathBuf> {
    let mut paths = vec![out.to_path_buf()];
    for (on, name) in [
        (aovs.depth, "depth"),
        (aovs.normal, "normal"),
        (aovs.albedo, "albedo"),
        (aovs.id, "id"),
        (aovs.variance, "variance"),
    ] {
        if on {
            paths.push(aov_path(out, name));
        }
    }
    paths
}

/// `dir/name.ext` gives `dir/name.partial.ext`: where an interrupted render's finished tiles go.
pub fn partial_path(out: &Path) -> PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "lucent".into());
    let extension = out
        .extension()
        .map(|e| e.to_string_lossy().into_owned())
        .unwrap_or_default();
    out.with_file_name(format!("{stem}.partial.{extension}"))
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
    if film.aovs.variance {
        let p = aov_path(out, "variance");
        write_exr_channel(&p, w, h, "Y", &film.variance)?;
        written.push(p);
    }
    Ok(written)
}

/// Binary PPM: 8 bits, or 16 bits big-endian (maxval 65535); no alpha. `data` as for PNG.
fn encode_ppm(width: u32, height: u32, data: &[u8], sixteen: bool) -> Vec<u8> {
    let max = if sixteen { 65535 } else { 255 };
    let mut bytes = format!("P6\n{width} {height}\n{max}\n").into_bytes();
    bytes.extend_from_slice(data);
    bytes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn output_options_parse_from_their_names() {
        assert_eq!("srgb".parse::<Encoding>(), Ok(Encoding::Srgb));
        assert_eq!("aces".parse::<ToneMap>(), Ok(ToneMap::Aces));
        assert_eq!("half".parse::<ExrPrecision>(), Ok(ExrPrecision::Half));
        assert_eq!(parse_bit_depth("16"), Ok(16));
        assert_eq!(
            "filmic".parse::<ToneMap>(),
            Err("unknown tone map 'filmic': expected clamp, reinhard or aces".to_string())
        );
        assert!("Linear"
            .parse::<Encoding>()
            .unwrap_err()
            .contains("linear or srgb"));
        assert!(parse_bit_depth("12").is_err());
    }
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
        assert_eq!(
            partial_path(Path::new("out/x.png")),
            PathBuf::from("out/x.partial.png")
        );
        let aovs = crate::film::AovSet::parse("normal,id").unwrap();
        assert_eq!(
            film_paths(Path::new("x.png"), aovs),
            [
                PathBuf::from("x.png"),
                "x.normal.exr".into(),
                "x.id.exr".into()
            ]
        );
    }

    #[test]
    fn an_output_is_checked_before_the_render() {
        let missing = Path::new("/nonexistent-lucent-dir/x.png");
        let message = check_output(missing).unwrap_err().to_string();
        assert!(
            message.contains("cannot be written") && message.contains("no such file"),
            "{message}"
        );
        let unknown = check_output(Path::new("x.jpg")).unwrap_err().to_string();
        assert!(unknown.contains("unsupported output format"), "{unknown}");
        let dir = std::env::temp_dir();
        assert_eq!(
            check_output(&dir.join("lucent-check.exr")).unwrap(),
            Format::Exr
        );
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
