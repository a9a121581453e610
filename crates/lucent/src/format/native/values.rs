//! Validated values of the native format. Each checks its range while it is deserialized, so a
//! bad value is reported at its own line and column (a radius of -1, a zero-length axis, `.nan`).

use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde::de::{self, value::SeqAccessDeserializer, Deserializer};
use serde::Deserialize;
use std::borrow::Cow;
use std::fmt;

/// Declares an f32 newtype that accepts only values passing `valid`, with its schema bounds.
macro_rules! scalar {
    ($(#[$doc:meta])* $name:ident, $what:literal, $valid:expr, $schema:tt) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct $name(pub f32);

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                let value = f32::deserialize(deserializer)?;
                let valid: fn(f32) -> bool = $valid;
                if value.is_finite() && valid(value) {
                    Ok($name(value))
                } else {
                    Err(de::Error::custom(format!(
                        concat!("expected ", $what, ", found {}"),
                        value
                    )))
                }
            }
        }

        impl JsonSchema for $name {
            fn schema_name() -> Cow<'static, str> {
                stringify!($name).into()
            }
            fn json_schema(_: &mut SchemaGenerator) -> Schema {
                json_schema!($schema)
            }
            fn inline_schema() -> bool {
                true
            }
        }
    };
}

scalar!(
    /// Any finite number.
    Number, "a finite number", |_| true, {"type": "number"});
scalar!(
    /// A finite number > 0.
    Positive, "a positive number", |v| v > 0.0, {"type": "number", "exclusiveMinimum": 0});
scalar!(
    /// A finite number >= 0.
    NonNegative, "a number >= 0", |v| v >= 0.0, {"type": "number", "minimum": 0});

/// Reads three finite numbers.
fn triple<'de, D: Deserializer<'de>>(deserializer: D) -> Result<[f32; 3], D::Error> {
    let [x, y, z] = <[Number; 3]>::deserialize(deserializer)?;
    Ok([x.0, y.0, z.0])
}

fn triple_schema(item: Schema) -> Schema {
    json_schema!({"type": "array", "items": item, "minItems": 3, "maxItems": 3})
}

/// A point or vector: `[x, y, z]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vector(pub [f32; 3]);

impl<'de> Deserialize<'de> for Vector {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        triple(deserializer).map(Vector)
    }
}

impl JsonSchema for Vector {
    fn schema_name() -> Cow<'static, str> {
        "Vector".into()
    }
    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        triple_schema(json_schema!({"type": "number"}))
    }
}

impl Vector {
    pub fn vec3(self) -> glam::Vec3 {
        glam::Vec3::from_array(self.0)
    }
}

/// A direction: `[x, y, z]`, not all zero (its length does not matter).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Direction(pub [f32; 3]);

impl<'de> Deserialize<'de> for Direction {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let v = triple(deserializer)?;
        let length = glam::Vec3::from_array(v).length();
        if length > 0.0 && length.is_finite() {
            Ok(Direction(v))
        } else {
            Err(de::Error::custom(
                "expected a direction, found a zero-length vector",
            ))
        }
    }
}

impl JsonSchema for Direction {
    fn schema_name() -> Cow<'static, str> {
        "Direction".into()
    }
    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        let mut schema = triple_schema(json_schema!({"type": "number"}));
        schema.insert(
            "description".into(),
            "A direction [x, y, z], not all zero; its length does not matter.".into(),
        );
        schema
    }
}

impl Direction {
    pub fn vec3(self) -> glam::Vec3 {
        glam::Vec3::from_array(self.0)
    }
}

/// A colour: `[r, g, b]`, linear, each >= 0 (values above 1 are allowed: bright lights).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Color(pub [f32; 3]);

impl<'de> Deserialize<'de> for Color {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let [r, g, b] = <[NonNegative; 3]>::deserialize(deserializer)?;
        Ok(Color([r.0, g.0, b.0]))
    }
}

impl JsonSchema for Color {
    fn schema_name() -> Cow<'static, str> {
        "Color".into()
    }
    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        triple_schema(json_schema!({"type": "number", "minimum": 0}))
    }
}

impl Color {
    pub fn vec3(self) -> glam::Vec3 {
        glam::Vec3::from_array(self.0)
    }
}

/// A value with the place it was written (line and column), for checks made after parsing:
/// names of materials and definitions, file paths.
#[derive(Clone, Debug)]
pub struct Located<T> {
    pub value: T,
    pub line: usize,
    pub column: usize,
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Located<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let spanned = serde_saphyr::Spanned::<T>::deserialize(deserializer)?;
        Ok(Located {
            value: spanned.value,
            line: spanned.referenced.line() as usize,
            column: spanned.referenced.column() as usize,
        })
    }
}

impl<T: JsonSchema> JsonSchema for Located<T> {
    fn schema_name() -> Cow<'static, str> {
        T::schema_name()
    }
    fn schema_id() -> Cow<'static, str> {
        T::schema_id()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        T::json_schema(generator)
    }
    fn inline_schema() -> bool {
        T::inline_schema()
    }
}

// Names are compared by their text only: the same name written in two places is one name.
impl<T: PartialEq> PartialEq for Located<T> {
    fn eq(&self, other: &Self) -> bool {
        self.value == other.value
    }
}

impl<T: Eq> Eq for Located<T> {}

impl<T: Ord> PartialOrd for Located<T> {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl<T: Ord> Ord for Located<T> {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.value.cmp(&other.value)
    }
}

/// Declares a u32 newtype accepting only `$min..=$max`.
macro_rules! bounded_integer {
    ($(#[$doc:meta])* $name:ident, $min:expr, $max:expr) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub struct $name(pub u32);

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                let value = u64::deserialize(deserializer)?;
                if ($min..=$max).contains(&value) {
                    Ok($name(value as u32))
                } else {
                    Err(de::Error::custom(format!(
                        "expected an integer from {} to {}, found {value}",
                        $min, $max
                    )))
                }
            }
        }

        impl JsonSchema for $name {
            fn schema_name() -> Cow<'static, str> {
                stringify!($name).into()
            }
            fn json_schema(_: &mut SchemaGenerator) -> Schema {
                json_schema!({"type": "integer", "minimum": $min, "maximum": $max})
            }
            fn inline_schema() -> bool {
                true
            }
        }
    };
}

bounded_integer!(
    /// An image side in pixels.
    Pixels, 1u64, 65536u64);
bounded_integer!(
    /// Samples per pixel.
    Samples, 1u64, 1_000_000u64);
bounded_integer!(
    /// A ray tree depth.
    Depth, 1u64, 1000u64);
bounded_integer!(
    /// Path-tracing bounces before Russian roulette.
    RouletteDepth, 1u64, 1_000_000u64);
bounded_integer!(
    /// Adaptive supersampling levels.
    Subdivisions, 0u64, 6u64);

/// Bits per channel of PNG and PPM output: 8 or 16.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BitDepth(pub u8);

impl<'de> Deserialize<'de> for BitDepth {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        match u64::deserialize(deserializer)? {
            8 => Ok(BitDepth(8)),
            16 => Ok(BitDepth(16)),
            other => Err(de::Error::custom(format!(
                "expected a bit depth of 8 or 16, found {other}"
            ))),
        }
    }
}

impl JsonSchema for BitDepth {
    fn schema_name() -> Cow<'static, str> {
        "BitDepth".into()
    }
    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        json_schema!({"type": "integer", "enum": [8, 16]})
    }
    fn inline_schema() -> bool {
        true
    }
}

bounded_integer!(
    /// Strata per side of an area light or ambient occlusion (samples x samples rays).
    LightSamples, 1u64, 64u64);

/// The factors of a `scale` step, [x, y, z] (one number is all three); none may be zero.
#[derive(Clone, Debug)]
pub struct ScaleFactors(pub [f32; 3]);

impl<'de> Deserialize<'de> for ScaleFactors {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        fn check<E: de::Error>(factors: [f32; 3]) -> Result<ScaleFactors, E> {
            if factors.iter().all(|f| *f != 0.0 && f.is_finite()) {
                Ok(ScaleFactors(factors))
            } else {
                Err(E::custom(
                    "a scale factor is zero: the transform would flatten the object (degenerate)",
                ))
            }
        }
        impl<'de> de::Visitor<'de> for Visitor {
            type Value = ScaleFactors;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a scale factor or [x, y, z] factors")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<ScaleFactors, E> {
                check([v as f32; 3])
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<ScaleFactors, E> {
                check([v as f32; 3])
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<ScaleFactors, E> {
                check([v as f32; 3])
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, seq: A) -> Result<ScaleFactors, A::Error> {
                let [x, y, z] = <[Number; 3]>::deserialize(SeqAccessDeserializer::new(seq))?;
                check([x.0, y.0, z.0])
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

impl JsonSchema for ScaleFactors {
    fn schema_name() -> Cow<'static, str> {
        "ScaleFactors".into()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let vector = generator.subschema_for::<Vector>();
        json_schema!({"oneOf": [{"type": "number"}, vector]})
    }
}
