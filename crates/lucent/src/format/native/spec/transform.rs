//! An object's (or texture's) `transform`: a list of steps, translate, rotate, scale and raw
//! matrices, applied in the order written; each may be keyframed.

use super::super::animation::{track_schema, Animated, EndTangents, Interpolation, Keys};
use super::super::values::{Direction, Number, ScaleFactors, Vector};
use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde::de::{self, value::MapAccessDeserializer, value::SeqAccessDeserializer, Deserializer};
use serde::Deserialize;
use std::borrow::Cow;
use std::fmt;

/// One step of a transform; a transform is a list of steps applied in the order written.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum TransformStep {
    /// Move by [x, y, z].
    Translate(Animated<Vector>),
    /// Rotate about the x, then y, then z axis by [x, y, z] degrees, or `{axis, angle}`.
    Rotate(Rotation),
    /// Scale uniformly by a number, or per axis by [x, y, z]; factors must not be zero.
    Scale(Animated<ScaleFactors>),
    /// A raw affine matrix: 3 or 4 rows of 4 numbers (row-major, acting on column vectors; a
    /// fourth row must be [0, 0, 0, 1]). It must be invertible.
    Matrix(Vec<[Number; 4]>),
}

#[derive(Clone, Debug)]
pub enum Rotation {
    Euler(Animated<Vector>),
    AxisAngle {
        axis: Animated<Direction>,
        angle: Animated<Number>,
    },
}

/// A rotation written as a mapping: `{axis, angle}` or keyframed Euler angles.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RotationMap {
    axis: Option<Animated<Direction>>,
    angle: Option<Animated<Number>>,
    keyframes: Option<Keys<Vector>>,
    interpolation: Option<Interpolation>,
    end_tangents: Option<EndTangents>,
}

/// A rotation as written, before its place is known.
enum RotationWritten {
    Euler([f32; 3]),
    Map(Box<RotationMap>),
}

impl<'de> Deserialize<'de> for RotationWritten {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> de::Visitor<'de> for Visitor {
            type Value = RotationWritten;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("[x, y, z] angles in degrees, {axis: [x, y, z], angle: degrees}, or {keyframes: [[time, [x, y, z]], ...]}")
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
                let [x, y, z] = <[Number; 3]>::deserialize(SeqAccessDeserializer::new(seq))?;
                Ok(RotationWritten::Euler([x.0, y.0, z.0]))
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
                RotationMap::deserialize(MapAccessDeserializer::new(map))
                    .map(|m| RotationWritten::Map(Box::new(m)))
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

impl<'de> Deserialize<'de> for Rotation {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let written = serde_saphyr::Spanned::<RotationWritten>::deserialize(deserializer)?;
        let (line, column) = (
            written.referenced.line() as usize,
            written.referenced.column() as usize,
        );
        match written.value {
            RotationWritten::Map(map) => rotation_from_map(*map, line, column),
            RotationWritten::Euler(angles) => Ok(Rotation::Euler(Vector(angles).into())),
        }
    }
}

/// The rotation a mapping gives: `{axis, angle}`, or keyframed Euler angles written at
/// `line`:`column`.
fn rotation_from_map<E: de::Error>(
    map: RotationMap,
    line: usize,
    column: usize,
) -> Result<Rotation, E> {
    match map {
        RotationMap {
            axis: Some(axis),
            angle: Some(angle),
            keyframes: None,
            interpolation: None,
            end_tangents: None,
        } => Ok(Rotation::AxisAngle { axis, angle }),
        RotationMap {
            axis: None,
            angle: None,
            keyframes: Some(keys),
            interpolation,
            end_tangents,
        } => Ok(Rotation::Euler(Animated::keyed(
            keys,
            interpolation.unwrap_or_default(),
            end_tangents.unwrap_or_default(),
            line,
            column,
        ))),
        _ => Err(E::custom(
            "a rotation mapping is either {axis, angle} (each may be keyframed) or {keyframes: [[time, [x, y, z]], ...]} of Euler angles",
        )),
    }
}

impl JsonSchema for Rotation {
    fn schema_name() -> Cow<'static, str> {
        "Rotation".into()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let vector = generator.subschema_for::<Vector>();
        let direction = generator.subschema_for::<Animated<Direction>>();
        let angle = generator.subschema_for::<Animated<Number>>();
        let keyed = track_schema(generator, vector.clone());
        json_schema!({
            "oneOf": [
                vector,
                {"type": "object", "additionalProperties": false, "required": ["axis", "angle"],
                 "properties": {"axis": direction, "angle": angle}},
                keyed
            ]
        })
    }
}
