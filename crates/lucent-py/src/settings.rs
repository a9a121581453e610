//! The option keywords of the Python calls, read by the library's parsers: the output settings
//! of `write_image` and `encode_png` (encoding, gamma, exposure, tone map, bit depth, EXR type)
//! and the `aovs` of `Scene.render` (the library's AOVs, and `alpha`). The render keywords
//! themselves go to `lucent::render::Overrides`, which checks them.

use lucent::film::AovSet;
use lucent::image::{Encoding, ExrPrecision, Output, ToneMap};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyString;

/// The output settings of `write_image`'s keywords (alpha off: the caller's arrays say).
pub fn parse_output(
    encoding: &str,
    gamma: Option<f32>,
    exposure: f32,
    tonemap: &str,
    bit_depth: u8,
    exr: &str,
) -> PyResult<Output> {
    let encoding = match gamma {
        // A gamma wins over the named encoding, which is then not looked at.
        Some(g) if !(g > 0.0 && g.is_finite()) => {
            return Err(PyValueError::new_err("gamma must be a positive number"))
        }
        Some(g) => Encoding::Gamma(g),
        None => encoding
            .parse::<Encoding>()
            .map_err(PyValueError::new_err)?,
    };
    let tone_map = tonemap.parse::<ToneMap>().map_err(PyValueError::new_err)?;
    let exr = exr.parse::<ExrPrecision>().map_err(PyValueError::new_err)?;
    let bit_depth = lucent::image::parse_bit_depth(&bit_depth.to_string())
        .map_err(|e| PyValueError::new_err(format!("bit_depth: {e}")))?;
    if !exposure.is_finite() {
        return Err(PyValueError::new_err("exposure must be a finite number"));
    }
    Ok(Output {
        encoding,
        exposure,
        tone_map,
        bit_depth,
        exr,
        alpha: false,
    })
}

/// The AOVs asked for (a list of names or one comma-separated string): the library's, and
/// whether `alpha` (the film's coverage) is among them.
pub fn parse_aovs(aovs: Option<&Bound<'_, PyAny>>) -> PyResult<(AovSet, bool)> {
    let Some(aovs) = aovs.filter(|a| !a.is_none()) else {
        return Ok((AovSet::default(), false));
    };
    let names: Vec<String> = match aovs.cast::<PyString>() {
        Ok(list) => list
            .to_str()?
            .split(',')
            .map(|s| s.trim().to_string())
            .collect(),
        Err(_) => aovs.extract()?,
    };
    let (alpha, rest): (Vec<String>, Vec<String>) = names
        .into_iter()
        .filter(|n| !n.is_empty())
        .partition(|n| n == "alpha");
    let set = rest
        .join(",")
        .parse::<AovSet>()
        .map_err(|e| PyValueError::new_err(e.replace("albedo or id", "albedo, id or alpha")))?;
    Ok((set, !alpha.is_empty()))
}
