//! OpenEXR encoding, into memory: linear half or float RGB(A) images after the exposure, single
//! float channels (the depth and id AOVs), and images with extra header attributes (a partial
//! render's place in the image).

use super::{ExrPrecision, Output};
use glam::Vec3;

/// Linear EXR, half or float, RGB or premultiplied RGBA, after the exposure.
pub(super) fn encode_exr(
    width: u32,
    height: u32,
    pixels: &[Vec3],
    alpha: Option<&[f32]>,
    output: &Output,
) -> Result<Vec<u8>, String> {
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
    in_memory(|out| image.write().to_buffered(out))
}

/// The file `write` writes, in memory.
fn in_memory(
    write: impl FnOnce(&mut std::io::Cursor<Vec<u8>>) -> exr::error::UnitResult,
) -> Result<Vec<u8>, String> {
    let mut bytes = std::io::Cursor::new(Vec::new());
    write(&mut bytes).map_err(|e| e.to_string())?;
    Ok(bytes.into_inner())
}

/// An EXR file of one 32-bit float channel (named `channel`).
pub fn encode_exr_channel(
    width: u32,
    height: u32,
    channel: &str,
    values: &[f32],
) -> Result<Vec<u8>, String> {
    use exr::prelude::*;
    let channels = AnyChannels::sort(smallvec::smallvec![AnyChannel::new(
        channel,
        FlatSamples::F32(values.to_vec())
    )]);
    let image = Image::from_channels((width as usize, height as usize), channels);
    in_memory(|out| image.write().to_buffered(out))
}

/// An EXR file of the given channels (sorted by name, as EXR wants) with extra header
/// attributes (metadata such as a partial render's place in the image).
pub fn encode_exr_with_attributes(
    width: u32,
    height: u32,
    channels: Vec<exr::prelude::AnyChannel<exr::prelude::FlatSamples>>,
    attributes: Vec<(&str, exr::prelude::AttributeValue)>,
) -> Result<Vec<u8>, String> {
    use exr::prelude::*;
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
    in_memory(|out| Image::from_layer(layer).write().to_buffered(out))
}
