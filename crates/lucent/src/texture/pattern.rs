//! Patterns: functions from a point in pattern space to a number in [0, 1], which colour maps,
//! colour pairs and scalar ranges turn into material values. Solid (3-D) patterns are evaluated
//! at the hit point in the object's own space, so the pattern moves with the object; 2-D patterns
//! (`uv_checker`, images) read the surface's uv or project the point (planar, spherical,
//! cylindrical).
//!
//! Scene syntax: one pattern key inside a texture, e.g. `{marble: {turbulence: 2}, color_map:
//! [...]}`; see docs/scene-format.md, "Textures", for every pattern and its parameters.

use super::image::{TextureImage, Wrap};
use super::noise::{fbm, noise3, turbulence, NOISE_BOUND};
use glam::{Affine3A, Vec2, Vec3};
use std::f32::consts::{PI, TAU};
use std::sync::Arc;

/// Where a texture is evaluated: the hit point in object space and the surface's uv.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TexturePoint {
    pub point: Vec3,
    pub uv: Vec2,
    /// The surface's interpolated vertex colour, white where it has none.
    pub color: Vec3,
    /// The surface's interpolated vertex alpha (glTF's COLOR_0 alpha), 1 where it has none.
    pub alpha: f32,
}

impl TexturePoint {
    /// A point with no vertex colour.
    pub fn new(point: Vec3, uv: Vec2) -> TexturePoint {
        TexturePoint {
            point,
            uv,
            color: Vec3::ONE,
            alpha: 1.0,
        }
    }
}

/// How a 2-D pattern finds its (u, v).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Projection {
    /// The surface's own uv (meshes with uvs, spheres, ...).
    #[default]
    Uv,
    /// u = x, v = y of pattern space (an image on the unit square of the x-y plane).
    Planar,
    /// Longitude and latitude about the z axis: u = atan2(y, x) / 2π + 1/2 in [0, 1), v = 1/2 +
    /// asin(z / |q|) / π (0 at the south pole, 1 at the north pole).
    Spherical,
    /// Around the z axis: u as for spherical, v = z (one image height per unit of z).
    Cylindrical,
}

impl Projection {
    /// The (u, v) of a point already in pattern space (for `Uv`, the transformed surface uv).
    #[inline]
    pub fn uv(self, q: Vec3) -> Vec2 {
        match self {
            Projection::Uv | Projection::Planar => Vec2::new(q.x, q.y),
            Projection::Spherical => {
                let r = q.length();
                let latitude = if r > 0.0 {
                    (q.z / r).clamp(-1.0, 1.0).asin()
                } else {
                    0.0
                };
                Vec2::new(longitude(q), 0.5 + latitude / PI)
            }
            Projection::Cylindrical => Vec2::new(longitude(q), q.z),
        }
    }
}

#[inline]
fn longitude(q: Vec3) -> f32 {
    q.y.atan2(q.x) / TAU + 0.5
}

/// Fractal sum settings: octaves, lacunarity (frequency factor per octave) and gain (amplitude
/// factor per octave).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fractal {
    pub octaves: u32,
    pub lacunarity: f32,
    pub gain: f32,
}

impl Default for Fractal {
    fn default() -> Self {
        Fractal {
            octaves: 6,
            lacunarity: 2.0,
            gain: 0.5,
        }
    }
}

impl Fractal {
    /// Σ_{k < octaves} |gain|^k: the largest amplitude of the sum (over the noise's own bound).
    fn amplitude(self) -> f32 {
        let mut sum = 0.0;
        let mut a = 1.0;
        for _ in 0..self.octaves.min(super::noise::MAX_OCTAVES) {
            sum += a;
            a *= self.gain.abs();
        }
        if sum > 0.0 {
            sum
        } else {
            1.0
        }
    }
}

/// A pattern: a number in [0, 1] at each point of pattern space.
#[derive(Clone, Debug, PartialEq)]
pub enum Pattern {
    /// 0 or 1 alternating between unit cubes.
    Checker,
    /// 0 or 1 alternating between unit squares of the projected (u, v).
    UvChecker(Projection),
    /// 0 or 1 alternating between unit slabs along x.
    Stripes,
    /// 0 or 1 alternating between unit-wide rings around the z axis.
    Rings,
    /// A ramp from 0 at the origin to 1 one unit along `direction` (clamped).
    Gradient(Vec3),
    /// Improved Perlin noise mapped from [-1, 1] to [0, 1]; `offset` is the seed's shift.
    Noise { offset: Vec3 },
    /// fBm (signed octaves) normalised by the fractal's amplitude into [0, 1].
    Fbm { offset: Vec3, fractal: Fractal },
    /// Perlin's turbulence (octaves of |noise|) normalised by the fractal's amplitude.
    Turbulence { offset: Vec3, fractal: Fractal },
    /// Veins: 1/2 + 1/2 sin(2π (x + strength · turbulence)).
    Marble {
        offset: Vec3,
        strength: f32,
        fractal: Fractal,
    },
    /// Growth rings about the z axis: a triangle wave of r + strength · noise.
    Wood { offset: Vec3, strength: f32 },
    /// Grainy stone: turbulence at 4 times the frequency, scaled up to fill [0, 1].
    Granite { offset: Vec3 },
    /// Worley cells: distance to the nearest of one jittered feature point per unit cell
    /// (clamped to [0, 1]).
    Cells { seed: u32 },
    /// An image's luminance at the projected (u, v).
    Image {
        image: Arc<TextureImage>,
        projection: Projection,
        wrap: Wrap,
    },
    /// glTF's alpha coverage with per-vertex alpha (COLOR_0's fourth component): the image's
    /// luminance at the surface uv (1 without an image) times `factor` times the surface's
    /// interpolated vertex alpha, and with a `cutoff` (MASK) 1 at or above it, else 0. Read
    /// without a surface ([`Pattern::value`]) the vertex alpha is 1.
    Coverage {
        image: Option<(Arc<TextureImage>, Wrap)>,
        factor: f32,
        cutoff: Option<f32>,
    },
}

/// The shift applied to the point for a noise seed: a hashed position in the noise's 256-cell
/// period, so each seed gives a different but repeatable field. Seed 0 is the reference noise.
pub fn seed_offset(seed: u32) -> Vec3 {
    if seed == 0 {
        return Vec3::ZERO;
    }
    let h = hash3(seed as i32, 0x5eed, 0x0ff5e7, 0);
    h * 256.0
}

/// Three pseudo-random numbers in [0, 1) from integer coordinates and a seed (a 32-bit integer
/// mixer; the same inputs always give the same outputs).
#[inline]
pub fn hash3(x: i32, y: i32, z: i32, seed: u32) -> Vec3 {
    let mut h = (x as u32)
        .wrapping_mul(0x8da6_b343)
        .wrapping_add((y as u32).wrapping_mul(0xd816_3841))
        .wrapping_add((z as u32).wrapping_mul(0xcb1a_b31f))
        .wrapping_add(seed.wrapping_mul(0x9e37_79b9));
    let mut next = || {
        h ^= h >> 16;
        h = h.wrapping_mul(0x7feb_352d);
        h ^= h >> 15;
        h = h.wrapping_mul(0x846c_a68b);
        h ^= h >> 16;
        (h >> 8) as f32 / (1u32 << 24) as f32
    };
    Vec3::new(next(), next(), next())
}

/// Small shift so that surfaces lying exactly on a cell boundary (a checker on the plane z = 0)
/// fall consistently into one cell instead of speckling with rounding.
const BOUNDARY_NUDGE: f32 = 1e-4;

#[inline]
fn parity(cells: i64) -> f32 {
    (cells.rem_euclid(2)) as f32
}

#[inline]
fn noise01(q: Vec3) -> f32 {
    (0.5 + 0.5 * noise3(q)).clamp(0.0, 1.0)
}

impl Pattern {
    /// The pattern at `q` (pattern space); `uv` is the surface uv already in pattern space.
    #[inline]
    pub fn value(&self, q: Vec3, uv: Vec2) -> f32 {
        match self {
            Pattern::Checker => {
                let c = (q + BOUNDARY_NUDGE).floor();
                parity(c.x as i64 + c.y as i64 + c.z as i64)
            }
            Pattern::UvChecker(projection) => {
                let st = project(*projection, q, uv) + BOUNDARY_NUDGE;
                parity(st.x.floor() as i64 + st.y.floor() as i64)
            }
            Pattern::Stripes => parity((q.x + BOUNDARY_NUDGE).floor() as i64),
            Pattern::Rings => parity(Vec2::new(q.x, q.y).length().floor() as i64),
            Pattern::Gradient(direction) => q.dot(*direction).clamp(0.0, 1.0),
            Pattern::Noise { offset } => noise01(q + *offset),
            Pattern::Fbm { offset, fractal } => {
                let sum = fbm(
                    q + *offset,
                    fractal.octaves,
                    fractal.lacunarity,
                    fractal.gain,
                );
                (0.5 + 0.5 * sum / fractal.amplitude()).clamp(0.0, 1.0)
            }
            Pattern::Turbulence { offset, fractal } => {
                let sum = turbulence(
                    q + *offset,
                    fractal.octaves,
                    fractal.lacunarity,
                    fractal.gain,
                );
                (sum / fractal.amplitude()).clamp(0.0, 1.0)
            }
            Pattern::Marble {
                offset,
                strength,
                fractal,
            } => {
                let t = turbulence(
                    q + *offset,
                    fractal.octaves,
                    fractal.lacunarity,
                    fractal.gain,
                );
                0.5 + 0.5 * (TAU * (q.x + strength * t)).sin()
            }
            Pattern::Wood { offset, strength } => {
                let r = Vec2::new(q.x, q.y).length() + strength * noise3(q + *offset);
                triangle_wave(r)
            }
            Pattern::Granite { offset } => {
                let t = turbulence(4.0 * q + *offset, 6, 2.0, 0.5);
                // Mean |noise| is about a quarter of its bound: stretch the common range.
                (2.0 * t / NOISE_BOUND as f32).clamp(0.0, 1.0)
            }
            Pattern::Cells { seed } => worley(q, *seed).min(1.0),
            Pattern::Image {
                image,
                projection,
                wrap,
            } => image.luminance(project(*projection, q, uv), *wrap),
            Pattern::Coverage { .. } => self.coverage(uv, 1.0),
        }
    }

    /// A [`Pattern::Coverage`] at the (transformed) uv with the surface's vertex alpha; other
    /// patterns' value at the origin.
    #[inline]
    fn coverage(&self, uv: Vec2, vertex_alpha: f32) -> f32 {
        let Pattern::Coverage {
            image,
            factor,
            cutoff,
        } = self
        else {
            return self.value(Vec3::ZERO, uv);
        };
        let texel = image
            .as_ref()
            .map_or(1.0, |(i, wrap)| i.luminance(uv, *wrap));
        let alpha = texel * factor * vertex_alpha;
        match cutoff {
            Some(c) => f32::from(alpha >= *c),
            None => alpha.clamp(0.0, 1.0),
        }
    }

    /// Does the value depend on the surface uv (so the loader knows a mesh without uvs gives a
    /// constant)?
    pub fn uses_uv(&self) -> bool {
        matches!(
            self,
            Pattern::UvChecker(Projection::Uv)
                | Pattern::Image {
                    projection: Projection::Uv,
                    ..
                }
                | Pattern::Coverage { image: Some(_), .. }
        )
    }
}

/// (u, v) of a 2-D pattern: the transformed surface uv, or the projected 3-D point.
#[inline]
fn project(projection: Projection, q: Vec3, uv: Vec2) -> Vec2 {
    match projection {
        Projection::Uv => uv,
        other => other.uv(q),
    }
}

/// 0 at even integers, 1 at odd ones, linear between: continuous bands.
#[inline]
fn triangle_wave(x: f32) -> f32 {
    let f = x.rem_euclid(2.0);
    if f <= 1.0 {
        f
    } else {
        2.0 - f
    }
}

/// Distance from q to the nearest feature point, one per unit cell at a hashed position. The
/// nearest point is always within the 27 cells around q's own (it is at most sqrt(3) away, and
/// every point further out is more than 1 away from q's cell).
fn worley(q: Vec3, seed: u32) -> f32 {
    let cell = q.floor();
    let (cx, cy, cz) = (cell.x as i32, cell.y as i32, cell.z as i32);
    let mut nearest = f32::INFINITY;
    for dz in -1..=1 {
        for dy in -1..=1 {
            for dx in -1..=1 {
                let (x, y, z) = (cx + dx, cy + dy, cz + dz);
                let feature = Vec3::new(x as f32, y as f32, z as f32) + hash3(x, y, z, seed);
                nearest = nearest.min(feature.distance_squared(q));
            }
        }
    }
    nearest.sqrt()
}

/// A pattern under a transform: the texture's `transform` places the pattern in object space,
/// so the pattern is read at pattern_from_object applied to the object-space point. For uv
/// patterns the transform applies to (u, v, 0).
#[derive(Clone, Debug, PartialEq)]
pub struct PlacedPattern {
    pub pattern: Pattern,
    pub pattern_from_object: Affine3A,
}

impl PlacedPattern {
    #[inline]
    pub fn value(&self, at: &TexturePoint) -> f32 {
        let q = self.pattern_from_object.transform_point3(at.point);
        let uv = if self.pattern.uses_uv() {
            let t = self
                .pattern_from_object
                .transform_point3(Vec3::new(at.uv.x, at.uv.y, 0.0));
            Vec2::new(t.x, t.y)
        } else {
            at.uv
        };
        if let Pattern::Coverage { .. } = &self.pattern {
            return self.pattern.coverage(uv, at.alpha);
        }
        self.pattern.value(q, uv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(p: Pattern, q: Vec3) -> f32 {
        p.value(q, Vec2::ZERO)
    }

    #[test]
    fn checker_alternates_between_unit_cubes() {
        assert_eq!(at(Pattern::Checker, Vec3::splat(0.5)), 0.0);
        assert_eq!(at(Pattern::Checker, Vec3::new(1.5, 0.5, 0.5)), 1.0);
        assert_eq!(at(Pattern::Checker, Vec3::new(1.5, 1.5, 0.5)), 0.0);
        assert_eq!(at(Pattern::Checker, Vec3::new(-0.5, 0.5, 0.5)), 1.0);
        // On the plane z = 0 (a floor) the value does not flicker with the sign of rounding.
        let above = at(Pattern::Checker, Vec3::new(0.5, 0.5, 1e-7));
        let below = at(Pattern::Checker, Vec3::new(0.5, 0.5, -1e-7));
        assert_eq!(above, below);
    }

    #[test]
    fn uv_checker_uses_the_surface_uv() {
        let p = Pattern::UvChecker(Projection::Uv);
        assert_eq!(p.value(Vec3::ZERO, Vec2::new(0.5, 0.5)), 0.0);
        assert_eq!(p.value(Vec3::ZERO, Vec2::new(1.5, 0.5)), 1.0);
        let planar = Pattern::UvChecker(Projection::Planar);
        assert_eq!(planar.value(Vec3::new(1.5, 0.5, 9.0), Vec2::ZERO), 1.0);
    }

    #[test]
    fn stripes_rings_gradient_known_values() {
        assert_eq!(at(Pattern::Stripes, Vec3::new(0.5, 7.0, 3.0)), 0.0);
        assert_eq!(at(Pattern::Stripes, Vec3::new(1.5, -7.0, 3.0)), 1.0);
        assert_eq!(at(Pattern::Rings, Vec3::new(0.6, 0.0, 5.0)), 0.0);
        assert_eq!(at(Pattern::Rings, Vec3::new(0.0, 1.2, 5.0)), 1.0);
        assert_eq!(at(Pattern::Rings, Vec3::new(1.5, 1.5, 0.0)), 0.0); // r = 2.12
        let g = Pattern::Gradient(Vec3::Z);
        assert_eq!(at(g.clone(), Vec3::new(4.0, 4.0, 0.25)), 0.25);
        assert_eq!(at(g.clone(), Vec3::new(0.0, 0.0, 3.0)), 1.0);
        assert_eq!(at(g, Vec3::new(0.0, 0.0, -3.0)), 0.0);
    }

    #[test]
    fn noise_patterns_are_one_half_at_lattice_points() {
        // Perlin noise is 0 at every lattice point: noise and fBm map that to 1/2, turbulence to 0.
        let lattice = Vec3::new(3.0, -2.0, 5.0);
        let offset = Vec3::ZERO;
        let fractal = Fractal {
            octaves: 4,
            lacunarity: 2.0,
            gain: 0.5,
        };
        assert_eq!(at(Pattern::Noise { offset }, lattice), 0.5);
        assert_eq!(at(Pattern::Fbm { offset, fractal }, lattice), 0.5);
        assert_eq!(at(Pattern::Turbulence { offset, fractal }, lattice), 0.0);
        // Marble with no turbulence at x = 1/4 is at the top of the sine.
        let marble = Pattern::Marble {
            offset,
            strength: 0.0,
            fractal,
        };
        assert!((at(marble, Vec3::new(0.25, 0.0, 0.0)) - 1.0).abs() < 1e-6);
        // Wood with no noise: r = 0.5 gives 0.5, r = 1 gives 1.
        let wood = Pattern::Wood {
            offset,
            strength: 0.0,
        };
        assert!((at(wood.clone(), Vec3::new(0.3, 0.4, 0.0)) - 0.5).abs() < 1e-6);
        assert!((at(wood, Vec3::new(0.6, 0.8, 0.0)) - 1.0).abs() < 1e-6);
    }

    #[test]
    #[allow(clippy::approx_constant)] // 3.14 is the reference implementation's test point
    fn noise_matches_the_reference_implementation() {
        // Perlin's reference gives 0.13691995878400012 at (3.14, 42, 7).
        let v = at(
            Pattern::Noise { offset: Vec3::ZERO },
            Vec3::new(3.14, 42.0, 7.0),
        );
        assert!((v - (0.5 + 0.5 * 0.136_919_96)).abs() < 1e-6);
    }

    #[test]
    fn seeds_change_the_field_repeatably() {
        let q = Vec3::new(0.3, 0.7, 0.1);
        let a = at(
            Pattern::Noise {
                offset: seed_offset(1),
            },
            q,
        );
        let b = at(
            Pattern::Noise {
                offset: seed_offset(2),
            },
            q,
        );
        let a2 = at(
            Pattern::Noise {
                offset: seed_offset(1),
            },
            q,
        );
        assert_eq!(a, a2);
        assert_ne!(a, b);
        assert_ne!(Pattern::Cells { seed: 1 }.value(q, Vec2::ZERO), {
            Pattern::Cells { seed: 2 }.value(q, Vec2::ZERO)
        });
    }

    #[test]
    fn cells_distance_is_the_brute_force_nearest_feature() {
        let seed = 7;
        for i in 0..50 {
            let q = hash3(i, 3, 4, 99) * 6.0 - 3.0;
            // Brute force over a 7^3 block of cells.
            let mut best = f32::INFINITY;
            for z in -5..=5 {
                for y in -5..=5 {
                    for x in -5..=5 {
                        let f = Vec3::new(x as f32, y as f32, z as f32) + hash3(x, y, z, seed);
                        best = best.min(f.distance(q));
                    }
                }
            }
            assert!((worley(q, seed) - best).abs() < 1e-5, "at {q}");
        }
        // At a feature point the distance is 0.
        let f = Vec3::new(2.0, 1.0, -1.0) + hash3(2, 1, -1, seed);
        assert!(worley(f, seed) < 1e-6);
    }

    /// Continuous patterns change by at most L |dq| between nearby points (L bounds the slope).
    #[test]
    fn continuous_patterns_are_continuous() {
        let offset = seed_offset(3);
        let fractal = Fractal::default();
        let patterns = [
            (Pattern::Gradient(Vec3::new(0.0, 0.0, 1.0)), 1.0),
            (Pattern::Noise { offset }, 4.0),
            (Pattern::Fbm { offset, fractal }, 4.0 * 6.0),
            (Pattern::Turbulence { offset, fractal }, 8.0 * 6.0),
            (
                Pattern::Marble {
                    offset,
                    strength: 1.0,
                    fractal,
                },
                200.0,
            ),
            (
                Pattern::Wood {
                    offset,
                    strength: 0.5,
                },
                5.0,
            ),
            (Pattern::Granite { offset }, 400.0),
            (Pattern::Cells { seed: 3 }, 1.01),
        ];
        let step = 1e-4;
        for (pattern, slope) in &patterns {
            for i in 0..200 {
                let q = hash3(i, 11, 5, 1) * 8.0 - 4.0;
                let d = (hash3(i, 12, 5, 1) - 0.5).normalize_or(Vec3::X) * step;
                let (a, b) = (at(pattern.clone(), q), at(pattern.clone(), q + d));
                assert!(
                    (a - b).abs() <= slope * step + 1e-5,
                    "{pattern:?} jumps from {a} to {b} at {q}"
                );
                assert!((0.0..=1.0).contains(&a), "{pattern:?} = {a} outside [0, 1]");
            }
        }
    }

    #[test]
    fn projections_known_values() {
        let s = Projection::Spherical;
        // +x axis: longitude 1/2, equator.
        assert!((s.uv(Vec3::X) - Vec2::new(0.5, 0.5)).length() < 1e-6);
        assert!((s.uv(Vec3::Z).y - 1.0).abs() < 1e-6);
        assert!((s.uv(-Vec3::Z).y).abs() < 1e-6);
        assert!((s.uv(Vec3::Y).x - 0.75).abs() < 1e-6);
        let c = Projection::Cylindrical;
        assert!((c.uv(Vec3::new(0.0, -2.0, 0.3)) - Vec2::new(0.25, 0.3)).length() < 1e-6);
    }

    #[test]
    fn placed_pattern_applies_its_transform() {
        // Stripes scaled by 2: pattern_from_object halves the point.
        let placed = PlacedPattern {
            pattern: Pattern::Stripes,
            pattern_from_object: Affine3A::from_scale(Vec3::splat(0.5)),
        };
        let at = |x: f32| placed.value(&TexturePoint::new(Vec3::new(x, 0.0, 0.0), Vec2::ZERO));
        assert_eq!((at(1.5), at(2.5)), (0.0, 1.0));
    }
}
