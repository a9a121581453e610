//! Reading glTF accessors: typed, possibly strided, possibly normalised views of a buffer, with
//! sparse substitutions. Every element is bounds-checked against its buffer view, so a bad
//! accessor is an error naming its JSON path (`accessors[4]`, reached from
//! `meshes[3].primitives[0].indices`), never a panic.

use super::document::Document;
use crate::format::LoadError;
use gltf::accessor::{DataType, Dimensions};

/// Bytes per component.
fn component_size(data_type: DataType) -> usize {
    match data_type {
        DataType::I8 | DataType::U8 => 1,
        DataType::I16 | DataType::U16 => 2,
        DataType::U32 | DataType::F32 => 4,
    }
}

/// One component at `bytes[0..]` as f32; normalised integers map to [0, 1] or [-1, 1].
fn component(bytes: &[u8], data_type: DataType, normalized: bool) -> f32 {
    let (value, scale) = match data_type {
        DataType::I8 => (bytes[0] as i8 as f32, 127.0),
        DataType::U8 => (bytes[0] as f32, 255.0),
        DataType::I16 => (i16::from_le_bytes([bytes[0], bytes[1]]) as f32, 32767.0),
        DataType::U16 => (u16::from_le_bytes([bytes[0], bytes[1]]) as f32, 65535.0),
        DataType::U32 => (
            u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) as f32,
            4294967295.0,
        ),
        DataType::F32 => (
            f32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]),
            1.0,
        ),
    };
    if normalized && data_type != DataType::F32 {
        (value / scale).max(-1.0)
    } else {
        value
    }
}

/// An index component as u32 (unsigned types only: the caller checks).
fn index_component(bytes: &[u8], data_type: DataType) -> u32 {
    match data_type {
        DataType::U8 => bytes[0] as u32,
        DataType::U16 => u16::from_le_bytes([bytes[0], bytes[1]]) as u32,
        _ => u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]),
    }
}

/// The raw element bytes of an accessor (dense part): `count` slices of `element` bytes.
fn elements<'d>(
    document: &'d Document,
    accessor: &gltf::Accessor,
    at: &str,
) -> Result<Vec<&'d [u8]>, LoadError> {
    let element = component_size(accessor.data_type()) * accessor.dimensions().multiplicity();
    let count = accessor.count();
    let Some(view) = accessor.view() else {
        // No view: all zeros (sparse values may follow); served from a static zero element.
        const ZEROS: [u8; 64] = [0; 64];
        return Ok(vec![&ZEROS[..element]; count]);
    };
    let bytes = document.view_bytes(&view)?;
    let stride = view.stride().unwrap_or(element).max(element);
    let offset = accessor.offset();
    let needed = count
        .checked_sub(1)
        .map(|last| {
            last.checked_mul(stride)
                .and_then(|x| x.checked_add(offset))
                .and_then(|x| x.checked_add(element))
        })
        .unwrap_or(Some(0));
    match needed {
        Some(needed) if needed <= bytes.len() => {}
        _ => {
            return Err(document.error(
                at,
                format!(
                    "{count} elements of {element} bytes (stride {stride}, offset {offset}) overrun bufferViews[{}] ({} bytes)",
                    view.index(),
                    bytes.len()
                ),
            ))
        }
    }
    Ok((0..count)
        .map(|i| &bytes[offset + i * stride..offset + i * stride + element])
        .collect())
}

/// Applies an accessor's sparse substitutions to `values` (each `width` floats).
fn apply_sparse<T: Copy>(
    document: &Document,
    accessor: &gltf::Accessor,
    at: &str,
    values: &mut [T],
    read: impl Fn(&[u8]) -> T,
) -> Result<(), LoadError> {
    let Some(sparse) = accessor.sparse() else {
        return Ok(());
    };
    let count = sparse.count();
    let index_view = sparse.indices().view();
    let index_type = match sparse.indices().index_type() {
        gltf::accessor::sparse::IndexType::U8 => DataType::U8,
        gltf::accessor::sparse::IndexType::U16 => DataType::U16,
        gltf::accessor::sparse::IndexType::U32 => DataType::U32,
    };
    let index_bytes = document.view_bytes(&index_view)?;
    let value_bytes = document.view_bytes(&sparse.values().view())?;
    let index_size = component_size(index_type);
    let element = component_size(accessor.data_type()) * accessor.dimensions().multiplicity();
    let (index_offset, value_offset) = (sparse.indices().offset(), sparse.values().offset());
    if index_offset + count * index_size > index_bytes.len()
        || value_offset + count * element > value_bytes.len()
    {
        return Err(document.error(
            &format!("{at}.sparse"),
            format!("{count} substitutions overrun their buffer views"),
        ));
    }
    for k in 0..count {
        let i = index_component(&index_bytes[index_offset + k * index_size..], index_type) as usize;
        let Some(slot) = values.get_mut(i) else {
            return Err(document.error(
                &format!("{at}.sparse.indices"),
                format!("index {i} out of range ({} elements)", accessor.count()),
            ));
        };
        *slot = read(&value_bytes[value_offset + k * element..value_offset + (k + 1) * element]);
    }
    Ok(())
}

/// The accessor's elements as `N`-float vectors; it must have `N` components per element.
pub fn floats<const N: usize>(
    document: &Document,
    accessor: &gltf::Accessor,
    used_at: &str,
) -> Result<Vec<[f32; N]>, LoadError> {
    let at = format!("accessors[{}]", accessor.index());
    if accessor.dimensions().multiplicity() != N {
        return Err(document.error(
            used_at,
            format!(
                "{at} is {}, expected {N} components",
                dimensions_name(accessor.dimensions())
            ),
        ));
    }
    let (data_type, normalized) = (accessor.data_type(), accessor.normalized());
    let size = component_size(data_type);
    let read = |bytes: &[u8]| -> [f32; N] {
        std::array::from_fn(|c| component(&bytes[c * size..], data_type, normalized))
    };
    let mut values: Vec<[f32; N]> = elements(document, accessor, &at)?
        .into_iter()
        .map(read)
        .collect();
    apply_sparse(document, accessor, &at, &mut values, read)?;
    Ok(values)
}

/// An index accessor's values: unsigned scalars.
pub fn indices(
    document: &Document,
    accessor: &gltf::Accessor,
    used_at: &str,
) -> Result<Vec<u32>, LoadError> {
    let at = format!("accessors[{}]", accessor.index());
    let data_type = accessor.data_type();
    if accessor.dimensions() != Dimensions::Scalar
        || !matches!(data_type, DataType::U8 | DataType::U16 | DataType::U32)
    {
        return Err(document.error(
            used_at,
            format!("{at} must be unsigned integer scalars to be indices"),
        ));
    }
    let read = |bytes: &[u8]| index_component(bytes, data_type);
    let mut values: Vec<u32> = elements(document, accessor, &at)?
        .into_iter()
        .map(read)
        .collect();
    apply_sparse(document, accessor, &at, &mut values, read)?;
    Ok(values)
}

fn dimensions_name(d: Dimensions) -> &'static str {
    match d {
        Dimensions::Scalar => "SCALAR",
        Dimensions::Vec2 => "VEC2",
        Dimensions::Vec3 => "VEC3",
        Dimensions::Vec4 => "VEC4",
        Dimensions::Mat2 => "MAT2",
        Dimensions::Mat3 => "MAT3",
        Dimensions::Mat4 => "MAT4",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalised_components_map_to_the_unit_range() {
        assert_eq!(component(&[255], DataType::U8, true), 1.0);
        assert_eq!(component(&[0x00, 0x80], DataType::I16, true), -1.0);
        assert_eq!(component(&[7], DataType::U8, false), 7.0);
        assert_eq!(component(&1.5f32.to_le_bytes(), DataType::F32, true), 1.5);
    }
}
