//! Animation in the native format: any animatable value (camera, light and transform keys) may be
//! written as a track of keyframes instead of a constant,
//!
//! ```yaml
//! position: { keyframes: [[0, [0, -8, 2]], [1, [8, 0, 2]], [2, [0, 8, 2]]], interpolation: smooth }
//! ```
//!
//! and the scene is resolved at one time (seconds; frame n is at time n / `animation.fps`).
//! Between keys a track interpolates `linear`ly, `smooth`ly (a Catmull-Rom spline through the
//! keys, with `end_tangents` from the end segments or `clamped` to zero) or holds (`step`);
//! before the first key and after the last it holds the end value. Vectors and colours are
//! interpolated per component. Key times must increase; the checks that hold for a constant
//! hold for every interpolated value too (a direction must not pass through zero).

use super::values::{Color, Direction, NonNegative, Number, Positive, ScaleFactors, Vector};
use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde::de::{
    self, value::MapAccessDeserializer, value::SeqAccessDeserializer, DeserializeSeed,
    Deserializer, IntoDeserializer,
};
use serde::Deserialize;
use std::borrow::Cow;
use std::fmt;
use std::marker::PhantomData;

/// The top-level `animation` entry: how frame numbers map to time.
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AnimationSpec {
    /// Frames per second: frame n is rendered at time n / fps seconds. Default 24.
    #[serde(default = "default_fps")]
    pub fps: Positive,
}

fn default_fps() -> Positive {
    Positive(24.0)
}

/// The time in seconds of frame `frame` at `fps` frames per second. Computed in f64 so that
/// frame n of any run is one number, rounded once.
pub fn time_of_frame(frame: u64, fps: f32) -> f32 {
    (frame as f64 / fps as f64) as f32
}

/// How a track moves between keys.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Interpolation {
    /// Straight lines between keys (default).
    #[default]
    Linear,
    /// A Catmull-Rom spline: passes through every key with a continuous slope.
    Smooth,
    /// Holds each key's value until the next key.
    Step,
}

/// The slope of a smooth track at its first and last keys.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum EndTangents {
    /// The slope of the end segment (default): the track leaves its end keys at the speed of the
    /// straight line to the neighbouring key.
    #[default]
    Segment,
    /// Zero slope: the track eases in and out of its end keys (and meets the hold smoothly).
    Clamped,
}

/// A value that interpolates as up to three numbers.
pub trait Keyable: Clone {
    /// The value's numbers (scalars use the first).
    fn components(&self) -> [f32; 3];
    /// The value interpolated numbers give, checked as the value is when written; Err says why.
    fn from_components(c: [f32; 3]) -> Result<Self, String>;
}

fn finite(c: [f32; 3]) -> Result<[f32; 3], String> {
    if c.iter().all(|v| v.is_finite()) {
        Ok(c)
    } else {
        Err("the interpolated value is not finite".into())
    }
}

impl Keyable for Number {
    fn components(&self) -> [f32; 3] {
        [self.0, 0.0, 0.0]
    }
    fn from_components(c: [f32; 3]) -> Result<Self, String> {
        finite(c).map(|c| Number(c[0]))
    }
}

impl Keyable for Positive {
    fn components(&self) -> [f32; 3] {
        [self.0, 0.0, 0.0]
    }
    fn from_components(c: [f32; 3]) -> Result<Self, String> {
        match finite(c)?[0] {
            v if v > 0.0 => Ok(Positive(v)),
            v => Err(format!(
                "the interpolated value {v} is not positive (a smooth track overshoots its keys; use linear)"
            )),
        }
    }
}

impl Keyable for NonNegative {
    fn components(&self) -> [f32; 3] {
        [self.0, 0.0, 0.0]
    }
    // A smooth track's dip below zero means "off": clamp rather than fail.
    fn from_components(c: [f32; 3]) -> Result<Self, String> {
        Ok(NonNegative(finite(c)?[0].max(0.0)))
    }
}

impl Keyable for Vector {
    fn components(&self) -> [f32; 3] {
        self.0
    }
    fn from_components(c: [f32; 3]) -> Result<Self, String> {
        finite(c).map(Vector)
    }
}

impl Keyable for Direction {
    fn components(&self) -> [f32; 3] {
        self.0
    }
    fn from_components(c: [f32; 3]) -> Result<Self, String> {
        let c = finite(c)?;
        if glam::Vec3::from_array(c).length() > 0.0 {
            Ok(Direction(c))
        } else {
            Err("the interpolated direction is zero (its keys point opposite ways)".into())
        }
    }
}

impl Keyable for Color {
    fn components(&self) -> [f32; 3] {
        self.0
    }
    // Overshoot below zero is clamped to black, as for NonNegative.
    fn from_components(c: [f32; 3]) -> Result<Self, String> {
        let c = finite(c)?;
        Ok(Color(c.map(|v| v.max(0.0))))
    }
}

impl Keyable for ScaleFactors {
    fn components(&self) -> [f32; 3] {
        self.0
    }
    fn from_components(c: [f32; 3]) -> Result<Self, String> {
        let c = finite(c)?;
        if c.iter().all(|f| *f != 0.0) {
            Ok(ScaleFactors(c))
        } else {
            Err("the interpolated scale has a zero factor (degenerate)".into())
        }
    }
}

/// The value of a track at `time`: `times` increase and `values` has one entry per time.
pub fn sample(
    times: &[f32],
    values: &[[f32; 3]],
    interpolation: Interpolation,
    end_tangents: EndTangents,
    time: f32,
) -> [f32; 3] {
    let (Some(&first), Some(&last)) = (times.first(), times.last()) else {
        return [0.0; 3];
    };
    // Hold outside the keys (NaN times hold the first value).
    if !(time > first) {
        return values[0];
    }
    if time >= last {
        return values[values.len() - 1];
    }
    // The segment [times[i], times[i + 1]) holding `time`.
    let i = times.partition_point(|t| *t <= time) - 1;
    let (t0, t1) = (times[i], times[i + 1]);
    let (p1, p2) = (values[i], values[i + 1]);
    let h = t1 - t0;
    let u = (time - t0) / h;
    match interpolation {
        Interpolation::Step => p1,
        Interpolation::Linear => std::array::from_fn(|k| p1[k] + (p2[k] - p1[k]) * u),
        Interpolation::Smooth => {
            // Slopes (per second): central differences inside, the end segment's or zero at
            // the ends.
            let slope = |j: usize| -> [f32; 3] {
                let n = times.len();
                let (a, b) = if j == 0 || j == n - 1 {
                    if end_tangents == EndTangents::Clamped {
                        return [0.0; 3];
                    }
                    if j == 0 {
                        (0, 1)
                    } else {
                        (n - 2, n - 1)
                    }
                } else {
                    (j - 1, j + 1)
                };
                let dt = times[b] - times[a];
                std::array::from_fn(|k| (values[b][k] - values[a][k]) / dt)
            };
            let (m1, m2) = (slope(i), slope(i + 1));
            // Cubic Hermite basis.
            let (u2, u3) = (u * u, u * u * u);
            let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
            let h10 = u3 - 2.0 * u2 + u;
            let h01 = -2.0 * u3 + 3.0 * u2;
            let h11 = u3 - u2;
            std::array::from_fn(|k| h00 * p1[k] + h10 * h * m1[k] + h01 * p2[k] + h11 * h * m2[k])
        }
    }
}

/// A keyframed value: at least one key, times increasing.
#[derive(Clone, Debug)]
pub struct Track<T> {
    pub times: Vec<f32>,
    pub values: Vec<T>,
    components: Vec<[f32; 3]>,
    pub interpolation: Interpolation,
    pub end_tangents: EndTangents,
    /// Where the track is written, for errors of interpolated values.
    pub line: usize,
    pub column: usize,
}

/// A value that is either a constant or a track of keyframes.
#[derive(Clone, Debug)]
pub enum Animated<T> {
    Constant(T),
    Keyed(Track<T>),
}

/// An interpolated value that fails the value's checks, at the track that produced it.
#[derive(Clone, Debug)]
pub struct AnimationError {
    pub line: usize,
    pub column: usize,
    pub message: String,
}

impl<T: Keyable> Animated<T> {
    /// The value at `time` (seconds). A key's own time gives exactly that key's value.
    pub fn at(&self, time: f32) -> Result<T, AnimationError> {
        match self {
            Animated::Constant(value) => Ok(value.clone()),
            Animated::Keyed(track) => {
                if let Some(i) = track.times.iter().position(|t| *t == time) {
                    return Ok(track.values[i].clone());
                }
                let c = sample(
                    &track.times,
                    &track.components,
                    track.interpolation,
                    track.end_tangents,
                    time,
                );
                T::from_components(c).map_err(|message| AnimationError {
                    line: track.line,
                    column: track.column,
                    message: format!("{message} at time {time}"),
                })
            }
        }
    }

    /// Whether the value changes with time.
    pub fn is_animated(&self) -> bool {
        matches!(self, Animated::Keyed(_))
    }
}

impl<T: Keyable> Animated<T> {
    /// A track of checked keys written at `line`:`column`.
    pub fn keyed(
        keys: Keys<T>,
        interpolation: Interpolation,
        end_tangents: EndTangents,
        line: usize,
        column: usize,
    ) -> Self {
        let (times, values): (Vec<f32>, Vec<T>) = keys.0.into_iter().unzip();
        Animated::Keyed(Track {
            components: values.iter().map(Keyable::components).collect(),
            times,
            values,
            interpolation,
            end_tangents,
            line,
            column,
        })
    }
}

impl<T> From<T> for Animated<T> {
    fn from(value: T) -> Self {
        Animated::Constant(value)
    }
}

/// The keys of a track as written, checked as they are read.
pub struct Keys<T>(Vec<(f32, T)>);

/// Reads one `[time, value]` pair, requiring a time after `previous`.
struct KeySeed<T> {
    previous: Option<f32>,
    marker: PhantomData<T>,
}

impl<'de, T: Deserialize<'de>> DeserializeSeed<'de> for KeySeed<T> {
    type Value = (f32, T);
    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> Result<(f32, T), D::Error> {
        struct Pair<T>(Option<f32>, PhantomData<T>);
        impl<'de, T: Deserialize<'de>> de::Visitor<'de> for Pair<T> {
            type Value = (f32, T);
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a keyframe [time, value]")
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, mut seq: A) -> Result<(f32, T), A::Error> {
                let shape = "a keyframe is [time, value]";
                let Some(Number(time)) = seq.next_element::<Number>()? else {
                    return Err(de::Error::custom(format!("{shape}, found []")));
                };
                if let Some(previous) = self.0 {
                    if time <= previous {
                        return Err(de::Error::custom(format!(
                            "keyframe times must increase: {time} follows {previous}"
                        )));
                    }
                }
                let Some(value) = seq.next_element::<T>()? else {
                    return Err(de::Error::custom(format!("{shape}, found only a time")));
                };
                if seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(de::Error::custom(format!(
                        "{shape}, found more than two items"
                    )));
                }
                Ok((time, value))
            }
        }
        deserializer.deserialize_seq(Pair(self.previous, PhantomData))
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Keys<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>> de::Visitor<'de> for Visitor<T> {
            type Value = Keys<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a list of keyframes [[time, value], ...]")
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, mut seq: A) -> Result<Keys<T>, A::Error> {
                let mut keys: Vec<(f32, T)> = Vec::new();
                while let Some(key) = seq.next_element_seed(KeySeed {
                    previous: keys.last().map(|k| k.0),
                    marker: PhantomData,
                })? {
                    keys.push(key);
                }
                if keys.is_empty() {
                    return Err(de::Error::custom("`keyframes` needs at least one key"));
                }
                Ok(Keys(keys))
            }
        }
        deserializer.deserialize_seq(Visitor(PhantomData))
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(bound = "T: Deserialize<'de>")]
struct TrackSpec<T> {
    keyframes: Keys<T>,
    #[serde(default)]
    interpolation: Interpolation,
    #[serde(default)]
    end_tangents: EndTangents,
}

/// An animatable value as written: a constant, or a mapping with `keyframes`.
enum Written<T> {
    Constant(T),
    Keyed(TrackSpec<T>),
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Written<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>> de::Visitor<'de> for Visitor<T> {
            type Value = Written<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a value, or {keyframes: [[time, value], ...]}")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Written<T>, E> {
                T::deserialize(v.into_deserializer()).map(Written::Constant)
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Written<T>, E> {
                T::deserialize(v.into_deserializer()).map(Written::Constant)
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Written<T>, E> {
                T::deserialize(v.into_deserializer()).map(Written::Constant)
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, seq: A) -> Result<Written<T>, A::Error> {
                T::deserialize(SeqAccessDeserializer::new(seq)).map(Written::Constant)
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<Written<T>, A::Error> {
                TrackSpec::deserialize(MapAccessDeserializer::new(map)).map(Written::Keyed)
            }
        }
        deserializer.deserialize_any(Visitor(PhantomData))
    }
}

impl<'de, T: Deserialize<'de> + Keyable> Deserialize<'de> for Animated<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let spanned = serde_saphyr::Spanned::<Written<T>>::deserialize(deserializer)?;
        Ok(match spanned.value {
            Written::Constant(value) => Animated::Constant(value),
            Written::Keyed(spec) => Animated::keyed(
                spec.keyframes,
                spec.interpolation,
                spec.end_tangents,
                spanned.referenced.line() as usize,
                spanned.referenced.column() as usize,
            ),
        })
    }
}

/// The schema of a keyframe track whose values follow `value`.
pub fn track_schema(generator: &mut SchemaGenerator, value: Schema) -> Schema {
    let interpolation = generator.subschema_for::<Interpolation>();
    let end_tangents = generator.subschema_for::<EndTangents>();
    json_schema!({
        "type": "object",
        "description": "Keyframes [[time in seconds, value], ...], times increasing; the value holds before the first and after the last.",
        "additionalProperties": false,
        "required": ["keyframes"],
        "properties": {
            "keyframes": {
                "type": "array",
                "minItems": 1,
                "items": {
                    "type": "array",
                    "minItems": 2,
                    "maxItems": 2,
                    "prefixItems": [{"type": "number"}, value]
                }
            },
            "interpolation": interpolation,
            "end_tangents": end_tangents
        }
    })
}

impl<T: JsonSchema> JsonSchema for Animated<T> {
    fn schema_name() -> Cow<'static, str> {
        format!("Animated{}", T::schema_name()).into()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let value = generator.subschema_for::<T>();
        let track = track_schema(generator, value.clone());
        json_schema!({"anyOf": [value, track]})
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scalar(v: &[f32]) -> Vec<[f32; 3]> {
        v.iter().map(|x| [*x, 0.0, 0.0]).collect()
    }

    fn at(times: &[f32], v: &[f32], i: Interpolation, e: EndTangents, t: f32) -> f32 {
        sample(times, &scalar(v), i, e, t)[0]
    }

    use EndTangents::{Clamped, Segment};
    use Interpolation::{Linear, Smooth, Step};

    #[test]
    fn linear_is_exact_at_keys_and_midpoints() {
        let (times, values) = ([0.0, 1.0, 3.0], [2.0, 4.0, -4.0]);
        for (t, v) in times.iter().zip(values) {
            assert_eq!(at(&times, &values, Linear, Segment, *t), v);
        }
        // Midpoints: the mean of the neighbours (exact in binary for these numbers).
        assert_eq!(at(&times, &values, Linear, Segment, 0.5), 3.0);
        assert_eq!(at(&times, &values, Linear, Segment, 2.0), 0.0);
        assert_eq!(at(&times, &values, Linear, Segment, 2.5), -2.0);
    }

    #[test]
    fn every_kind_holds_outside_the_keys() {
        let (times, values) = ([1.0, 2.0, 4.0], [5.0, 7.0, 1.0]);
        for kind in [Linear, Smooth, Step] {
            for ends in [Segment, Clamped] {
                assert_eq!(at(&times, &values, kind, ends, -10.0), 5.0);
                assert_eq!(at(&times, &values, kind, ends, 1.0), 5.0);
                assert_eq!(at(&times, &values, kind, ends, 4.0), 1.0);
                assert_eq!(at(&times, &values, kind, ends, 99.0), 1.0);
                assert_eq!(at(&times, &values, kind, ends, f32::NAN), 5.0);
            }
        }
    }

    #[test]
    fn step_holds_each_key_until_the_next() {
        let (times, values) = ([0.0, 1.0, 2.0], [3.0, 8.0, 9.0]);
        assert_eq!(at(&times, &values, Step, Segment, 0.999), 3.0);
        assert_eq!(at(&times, &values, Step, Segment, 1.0), 8.0);
        assert_eq!(at(&times, &values, Step, Segment, 1.5), 8.0);
    }

    #[test]
    fn smooth_passes_through_every_key() {
        let (times, values) = ([0.0, 0.5, 2.0, 2.25, 5.0], [1.0, -3.0, 7.5, 2.0, 0.125]);
        for ends in [Segment, Clamped] {
            for (t, v) in times.iter().zip(values) {
                assert_eq!(at(&times, &values, Smooth, ends, *t), v);
            }
        }
    }

    #[test]
    fn smooth_reproduces_a_linear_sequence_even_with_uneven_times() {
        // Central and end-segment differences of a line are its slope, so the spline is the line.
        let line = |t: f32| 3.0 * t - 2.0;
        let times = [0.0, 0.5, 2.0, 3.0, 6.0];
        let values = times.map(line);
        for k in 0..=60 {
            let t = k as f32 * 0.1;
            let got = at(&times, &values, Smooth, Segment, t);
            assert!((got - line(t)).abs() < 1e-5, "t={t}: {got} vs {}", line(t));
        }
    }

    #[test]
    fn smooth_reproduces_a_quadratic_between_inner_keys_of_even_times() {
        // With even spacing the central difference is a quadratic's exact derivative, and a
        // cubic Hermite segment with exact end values and slopes is the quadratic itself.
        let quadratic = |t: f32| 0.5 * t * t - t + 2.0;
        let times = [0.0, 1.0, 2.0, 3.0, 4.0];
        let values = times.map(quadratic);
        for k in 0..=20 {
            let t = 1.0 + k as f32 * 0.1; // segments [1, 2] and [2, 3]: both ends inner keys
            let got = at(&times, &values, Smooth, Segment, t);
            assert!(
                (got - quadratic(t)).abs() < 1e-5,
                "t={t}: {got} vs {}",
                quadratic(t)
            );
        }
        // The end segments use one-sided slopes, so they are not the quadratic.
        let off = at(&times, &values, Smooth, Segment, 0.5) - quadratic(0.5);
        assert!(off.abs() > 1e-3);
    }

    #[test]
    fn clamped_ends_have_zero_slope_and_segment_ends_the_segment_slope() {
        let (times, values) = ([0.0, 1.0, 2.0], [0.0, 1.0, 4.0]);
        let slope = |ends, t: f32| {
            let d = 1e-3;
            (at(&times, &values, Smooth, ends, t + d) - at(&times, &values, Smooth, ends, t)) / d
        };
        assert!(slope(Clamped, 0.0).abs() < 1e-2);
        assert!((slope(Segment, 0.0) - 1.0).abs() < 1e-2);
        // At the last key, looking backwards: the last segment rises by 3 per second.
        let back = |ends| {
            let d = 1e-3;
            (at(&times, &values, Smooth, ends, 2.0) - at(&times, &values, Smooth, ends, 2.0 - d))
                / d
        };
        assert!(back(Clamped).abs() < 2e-2);
        assert!((back(Segment) - 3.0).abs() < 2e-2);
    }

    #[test]
    fn vectors_interpolate_per_component() {
        let times = [0.0, 2.0];
        let values = [[0.0, 10.0, -4.0], [2.0, 20.0, 4.0]];
        assert_eq!(
            sample(&times, &values, Linear, Segment, 1.0),
            [1.0, 15.0, 0.0]
        );
    }

    #[test]
    fn interpolated_values_are_checked_like_written_ones() {
        assert!(Direction::from_components([0.0, 0.0, 0.0]).is_err());
        assert!(Positive::from_components([-0.5, 0.0, 0.0]).is_err());
        assert!(ScaleFactors::from_components([1.0, 0.0, 1.0]).is_err());
        assert_eq!(
            NonNegative::from_components([-0.5, 0.0, 0.0]).unwrap().0,
            0.0
        );
        assert_eq!(
            Color::from_components([-1.0, 0.5, 2.0]).unwrap().0,
            [0.0, 0.5, 2.0]
        );
    }

    #[test]
    fn frame_times_are_frame_over_fps() {
        assert_eq!(time_of_frame(0, 24.0), 0.0);
        assert_eq!(time_of_frame(12, 24.0), 0.5);
        assert_eq!(time_of_frame(3, 30.0), 0.1);
    }
}
