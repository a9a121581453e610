//! Lights: what illuminates a surface, from where, and how shadow rays toward it are tested.
//!
//! Every light has a colour (its intensity per channel, already multiplied by the scene's
//! `intensity`) and a shadow mode. The kinds, as written in the native format's `lights` list:
//!
//! - `point: { position, inverse_square: false }`: light from one point. Without falloff (the
//!   default, the classic and SPD look) the intensity is the same at any distance; with
//!   `inverse_square: true` it is `color / d^2` (so `color` is the intensity at distance 1).
//! - `directional: { direction }`: parallel light travelling along `direction` (a sun); shadow
//!   rays are unbounded.
//! - `spot: { position, direction | point_at, cone_angle, penumbra_angle }`: a point light limited
//!   to a cone. Full intensity within `cone_angle - penumbra_angle` of the axis, none beyond
//!   `cone_angle`, and between them a smoothstep `3t^2 - 2t^3` of t = (cos a - cos outer) /
//!   (cos inner - cos outer).
//! - `rectangle`, `disc`, `sphere`: area lights, sampled in `samples x samples` strata, each
//!   jittered by the sample's random stream, so shadows are soft. As in POV-Ray, an area light is
//!   an array of point lights whose intensities add up to `color`: far away it lights like a point
//!   light of the same colour. A sphere light is sampled over the cone of directions it subtends
//!   from the shaded point. Area lights are not visible to eye or reflection rays (as in
//!   POV-Ray); put an object there to see them.
//! - `ambient_occlusion`: a sky light. `samples x samples` cosine-weighted directions over the
//!   hemisphere around the normal, each unblocked one within `max_distance` adding
//!   `color / samples^2` times the surface's diffuse colour (Tachyon's ambient occlusion). An open
//!   plane receives exactly `color`.
//!
//! Shadow modes: `filtered` (the default) multiplies the light by colour x transmission of every
//! transmitting surface the shadow ray crosses (no refraction bending) and is stopped by any
//! opaque one; `opaque` lets any surface block the light (the SPD protocol: NFF scenes use it);
//! `none` casts no shadow rays.

use crate::geometry::orthonormal_basis;
use crate::rng::Rng;
use glam::Vec3;
use std::f32::consts::{FRAC_PI_4, TAU};

/// How shadow rays toward a light treat what they meet.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Shadows {
    /// Transmitting surfaces tint the light by colour x transmission; opaque ones block it.
    #[default]
    Filtered,
    /// Any surface blocks the light (the SPD protocol).
    Opaque,
    /// No shadow rays: the light reaches every surface facing it.
    None,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Light {
    pub kind: LightKind,
    /// Intensity per channel.
    pub color: Vec3,
    pub shadows: Shadows,
}

#[derive(Clone, Debug, PartialEq)]
pub enum LightKind {
    Point {
        position: Vec3,
        inverse_square: bool,
    },
    Directional {
        /// Unit vector from the scene toward the light (against the light's travel).
        to_light: Vec3,
    },
    Spot(Spot),
    /// The parallelogram `corner + s edge_u + t edge_v`, s and t in [0, 1].
    Rectangle {
        corner: Vec3,
        edge_u: Vec3,
        edge_v: Vec3,
        strata: u32,
        inverse_square: bool,
    },
    Disc {
        center: Vec3,
        /// Orthonormal axes of the disc's plane, scaled by its radius.
        axis_u: Vec3,
        axis_v: Vec3,
        strata: u32,
        inverse_square: bool,
    },
    Sphere {
        center: Vec3,
        radius: f32,
        strata: u32,
        inverse_square: bool,
    },
    AmbientOcclusion {
        strata: u32,
        max_distance: f32,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Spot {
    pub position: Vec3,
    /// Unit vector along the cone's axis, away from the light.
    pub axis: Vec3,
    /// Cosine of the angle within which the light has full intensity.
    pub cos_inner: f32,
    /// Cosine of the cone's half-angle, beyond which there is no light.
    pub cos_outer: f32,
    pub inverse_square: bool,
}

impl Spot {
    /// The fraction of the intensity sent along unit direction `from_light`.
    #[inline]
    pub fn cone_factor(&self, from_light: Vec3) -> f32 {
        let cosine = self.axis.dot(from_light);
        if cosine >= self.cos_inner {
            1.0
        } else if cosine <= self.cos_outer {
            0.0
        } else {
            let t = (cosine - self.cos_outer) / (self.cos_inner - self.cos_outer);
            t * t * (3.0 - 2.0 * t)
        }
    }
}

/// One direction toward a light as seen from a point: where to send the shadow ray and what
/// arrives if nothing is in the way.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit vector from the point toward the light.
    pub direction: Vec3,
    /// How far the shadow ray goes (infinite for directional light).
    pub distance: f32,
    pub intensity: Vec3,
}

impl Light {
    /// A point light without falloff and with opaque shadows: the NFF / SPD light.
    pub fn point(position: Vec3, color: Vec3) -> Light {
        Light {
            kind: LightKind::Point {
                position,
                inverse_square: false,
            },
            color,
            shadows: Shadows::Opaque,
        }
    }

    /// How many samples [`Light::sample`] takes: one for point, directional and spot lights,
    /// strata^2 for area lights.
    #[inline]
    pub fn sample_count(&self) -> u32 {
        match &self.kind {
            LightKind::Point { .. } | LightKind::Directional { .. } | LightKind::Spot(_) => 1,
            LightKind::Rectangle { strata, .. }
            | LightKind::Disc { strata, .. }
            | LightKind::Sphere { strata, .. }
            | LightKind::AmbientOcclusion { strata, .. } => strata * strata,
        }
    }

    /// Sample `index` (< [`Light::sample_count`]) of the light seen from `point`; area lights
    /// jitter it within its stratum with `rng`. None when the point receives nothing from it
    /// (outside a spot's cone, at the light's position). Not for ambient occlusion, which
    /// samples around the surface normal ([`cosine_direction`]).
    #[inline]
    pub fn sample(&self, point: Vec3, index: u32, rng: &mut Rng) -> Option<LightSample> {
        match &self.kind {
            LightKind::Point {
                position,
                inverse_square,
            } => toward(point, *position, self.color, *inverse_square),
            LightKind::Directional { to_light } => Some(LightSample {
                direction: *to_light,
                distance: f32::INFINITY,
                intensity: self.color,
            }),
            LightKind::Spot(spot) => {
                let mut sample = toward(point, spot.position, self.color, spot.inverse_square)?;
                let factor = spot.cone_factor(-sample.direction);
                if factor <= 0.0 {
                    return None;
                }
                sample.intensity *= factor;
                Some(sample)
            }
            LightKind::Rectangle {
                corner,
                edge_u,
                edge_v,
                strata,
                inverse_square,
            } => {
                let (s, t) = stratum(index, *strata, rng);
                let on_light = *corner + *edge_u * s + *edge_v * t;
                toward(point, on_light, self.share(), *inverse_square)
            }
            LightKind::Disc {
                center,
                axis_u,
                axis_v,
                strata,
                inverse_square,
            } => {
                let (s, t) = stratum(index, *strata, rng);
                let (x, y) = concentric_disc(s, t);
                let on_light = *center + *axis_u * x + *axis_v * y;
                toward(point, on_light, self.share(), *inverse_square)
            }
            LightKind::Sphere {
                center,
                radius,
                strata,
                inverse_square,
            } => {
                let (s, t) = stratum(index, *strata, rng);
                sphere_sample(point, *center, *radius, s, t, self.share(), *inverse_square)
            }
            LightKind::AmbientOcclusion { .. } => None,
        }
    }

    /// One area-light sample's part of the colour.
    #[inline]
    fn share(&self) -> Vec3 {
        self.color / self.sample_count() as f32
    }
}

/// Toward a point on a light; None when `point` is on it.
#[inline]
fn toward(point: Vec3, on_light: Vec3, color: Vec3, inverse_square: bool) -> Option<LightSample> {
    let to = on_light - point;
    let distance_squared = to.length_squared();
    let distance = distance_squared.sqrt();
    if !(distance > 0.0) {
        return None;
    }
    let intensity = if inverse_square {
        color / distance_squared
    } else {
        color
    };
    Some(LightSample {
        direction: to / distance,
        distance,
        intensity,
    })
}

/// A point in cell `index` of a `strata x strata` grid over the unit square, jittered.
#[inline]
pub fn stratum(index: u32, strata: u32, rng: &mut Rng) -> (f32, f32) {
    let (column, row) = (index % strata, index / strata);
    let inverse = 1.0 / strata as f32;
    (
        (column as f32 + rng.next_f32()) * inverse,
        (row as f32 + rng.next_f32()) * inverse,
    )
}

/// Shirley and Chiu's concentric map from the unit square onto the unit disc: area-preserving,
/// so strata of the square stay compact, equal-area cells of the disc.
#[inline]
pub fn concentric_disc(s: f32, t: f32) -> (f32, f32) {
    let (a, b) = (2.0 * s - 1.0, 2.0 * t - 1.0);
    if a == 0.0 && b == 0.0 {
        return (0.0, 0.0);
    }
    let (radius, angle) = if a.abs() > b.abs() {
        (a, FRAC_PI_4 * (b / a))
    } else {
        (b, 2.0 * FRAC_PI_4 - FRAC_PI_4 * (a / b))
    };
    (radius * angle.cos(), radius * angle.sin())
}

/// A direction about unit `normal` with density cos(theta) / pi, from (s, t) in the unit square
/// (Malley's method: a uniform point on the disc lifted onto the hemisphere).
#[inline]
pub fn cosine_direction(normal: Vec3, s: f32, t: f32) -> Vec3 {
    let (x, y) = concentric_disc(s, t);
    let z = (1.0 - x * x - y * y).max(0.0).sqrt();
    let (u, v) = orthonormal_basis(normal);
    u * x + v * y + normal * z
}

/// A direction toward the sphere light, uniform over the cone it subtends from `point`, and the
/// distance to its near surface. From inside the sphere, the light comes from its centre.
#[inline]
fn sphere_sample(
    point: Vec3,
    center: Vec3,
    radius: f32,
    s: f32,
    t: f32,
    color: Vec3,
    inverse_square: bool,
) -> Option<LightSample> {
    let to_center = center - point;
    let distance_squared = to_center.length_squared();
    if distance_squared <= radius * radius {
        return toward(point, center, color, inverse_square);
    }
    let distance = distance_squared.sqrt();
    let w = to_center / distance;
    let sin2_max = (radius * radius / distance_squared).min(1.0);
    let cos_max = (1.0 - sin2_max).sqrt();
    let cos_theta = 1.0 - s * (1.0 - cos_max);
    let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
    let phi = TAU * t;
    let (u, v) = orthonormal_basis(w);
    let direction =
        (u * (sin_theta * phi.cos()) + v * (sin_theta * phi.sin()) + w * cos_theta).normalize();
    // Nearest crossing of the sphere along the direction (the discriminant is >= 0 inside the
    // cone up to rounding).
    let along = distance * cos_theta;
    let discriminant = (radius * radius - distance_squared * sin_theta * sin_theta).max(0.0);
    let to_surface = (along - discriminant.sqrt()).max(0.0);
    let intensity = if inverse_square {
        color / (to_surface * to_surface).max(f32::MIN_POSITIVE)
    } else {
        color
    };
    Some(LightSample {
        direction,
        distance: to_surface,
        intensity,
    })
}

/// The SPD protocol's suggestion for n uncoloured lights: each light, and the ambient term, get
/// intensity sqrt(n) / (2 n). With no lights the ambient term alone lights the scene at 0.5.
pub fn spd_intensity(lights: usize) -> f32 {
    if lights == 0 {
        0.5
    } else {
        (lights as f32).sqrt() / (2.0 * lights as f32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rng() -> Rng {
        Rng::new(7, 0)
    }

    #[test]
    fn spd_intensity_values() {
        assert_eq!(spd_intensity(1), 0.5);
        assert!((spd_intensity(4) - 0.25).abs() < 1e-7);
        assert!((spd_intensity(3) - 3f32.sqrt() / 6.0).abs() < 1e-7);
    }

    #[test]
    fn point_light_direction_distance_and_no_falloff() {
        let l = Light::point(Vec3::new(0.0, 0.0, 2.0), Vec3::ONE);
        assert_eq!(l.sample_count(), 1);
        let s = l.sample(Vec3::ZERO, 0, &mut rng()).unwrap();
        assert_eq!(
            (s.direction, s.distance, s.intensity),
            (Vec3::Z, 2.0, Vec3::ONE)
        );
        let far = l.sample(Vec3::new(0.0, 0.0, -98.0), 0, &mut rng()).unwrap();
        assert_eq!(far.intensity, Vec3::ONE, "no falloff by default");
        assert!(l.sample(Vec3::new(0.0, 0.0, 2.0), 0, &mut rng()).is_none());
    }

    #[test]
    fn inverse_square_falloff_is_one_over_distance_squared() {
        let color = Vec3::new(2.0, 1.0, 0.5);
        let l = Light {
            kind: LightKind::Point {
                position: Vec3::new(1.0, -2.0, 3.0),
                inverse_square: true,
            },
            color,
            shadows: Shadows::Filtered,
        };
        for d in [0.25f32, 1.0, 2.0, 3.0, 10.0, 1000.0] {
            let point = Vec3::new(1.0, -2.0, 3.0) - Vec3::new(0.6, 0.0, 0.8) * d;
            let s = l.sample(point, 0, &mut rng()).unwrap();
            let expected = color / (d * d);
            assert!(
                ((s.intensity - expected) / expected).abs().max_element() < 1e-5,
                "at {d}: {:?} vs {expected:?}",
                s.intensity
            );
        }
        // Doubling the distance quarters the light.
        let near = l.sample(Vec3::new(1.0, -2.0, 1.0), 0, &mut rng()).unwrap();
        let far = l.sample(Vec3::new(1.0, -2.0, -1.0), 0, &mut rng()).unwrap();
        assert_eq!(near.intensity, far.intensity * 4.0);
    }

    fn spot(cone: f32, penumbra: f32) -> Light {
        Light {
            kind: LightKind::Spot(Spot {
                position: Vec3::new(0.0, 0.0, 10.0),
                axis: -Vec3::Z,
                cos_inner: (cone - penumbra).to_radians().cos(),
                cos_outer: cone.to_radians().cos(),
                inverse_square: false,
            }),
            color: Vec3::ONE,
            shadows: Shadows::Filtered,
        }
    }

    /// The point on the floor (z = 0) seen from the spot at `degrees` off its axis.
    fn floor_at(degrees: f32) -> Vec3 {
        Vec3::new(10.0 * degrees.to_radians().tan(), 0.0, 0.0)
    }

    #[test]
    fn spot_cone_boundary_is_sharp_without_penumbra() {
        let l = spot(30.0, 0.0);
        for inside in [0.0f32, 10.0, 29.9] {
            let s = l.sample(floor_at(inside), 0, &mut rng()).unwrap();
            assert_eq!(s.intensity, Vec3::ONE, "{inside} degrees");
        }
        for outside in [30.1f32, 45.0, 80.0] {
            assert!(l.sample(floor_at(outside), 0, &mut rng()).is_none());
        }
        // Behind the light.
        assert!(l.sample(Vec3::new(0.0, 0.0, 20.0), 0, &mut rng()).is_none());
    }

    #[test]
    fn spot_penumbra_is_a_smoothstep_of_the_cosine() {
        let (cone, penumbra) = (40.0f32, 20.0f32);
        let l = spot(cone, penumbra);
        let (inner, outer) = (
            (cone - penumbra).to_radians().cos(),
            cone.to_radians().cos(),
        );
        assert_eq!(
            l.sample(floor_at(19.0), 0, &mut rng()).unwrap().intensity,
            Vec3::ONE
        );
        assert!(l.sample(floor_at(40.5), 0, &mut rng()).is_none());
        for degrees in [21.0f32, 25.0, 30.0, 35.0, 39.0] {
            let t = (degrees.to_radians().cos() - outer) / (inner - outer);
            let expected = 3.0 * t * t - 2.0 * t * t * t;
            let got = l
                .sample(floor_at(degrees), 0, &mut rng())
                .unwrap()
                .intensity
                .x;
            assert!(
                (got - expected).abs() < 2e-4,
                "{degrees}: {got} vs {expected}"
            );
        }
        // Monotone across the penumbra, and continuous at both of its edges.
        let values: Vec<f32> = (0..=80)
            .map(|k| {
                let a = 19.5 + k as f32 * 0.25;
                l.sample(floor_at(a), 0, &mut rng())
                    .map_or(0.0, |s| s.intensity.x)
            })
            .collect();
        assert!(values.windows(2).all(|w| w[1] <= w[0] + 1e-6));
        assert!(values.windows(2).all(|w| (w[0] - w[1]).abs() < 0.05));
    }

    #[test]
    fn directional_light_is_the_same_everywhere_and_unbounded() {
        let l = Light {
            kind: LightKind::Directional { to_light: Vec3::Z },
            color: Vec3::splat(0.7),
            shadows: Shadows::Filtered,
        };
        for p in [Vec3::ZERO, Vec3::new(1e4, -3.0, 5.0)] {
            let s = l.sample(p, 0, &mut rng()).unwrap();
            assert_eq!(s.direction, Vec3::Z);
            assert_eq!(s.intensity, Vec3::splat(0.7));
            assert!(s.distance.is_infinite());
        }
    }

    #[test]
    fn area_light_samples_cover_their_strata_and_add_up_to_the_colour() {
        let strata = 4;
        let l = Light {
            kind: LightKind::Rectangle {
                corner: Vec3::new(-1.0, -2.0, 5.0),
                edge_u: Vec3::new(2.0, 0.0, 0.0),
                edge_v: Vec3::new(0.0, 4.0, 0.0),
                strata,
                inverse_square: false,
            },
            color: Vec3::new(1.0, 2.0, 3.0),
            shadows: Shadows::Filtered,
        };
        assert_eq!(l.sample_count(), 16);
        let mut r = rng();
        let mut total = Vec3::ZERO;
        for index in 0..16 {
            let s = l.sample(Vec3::ZERO, index, &mut r).unwrap();
            total += s.intensity;
            let hit = s.direction * s.distance;
            assert!((hit.z - 5.0).abs() < 1e-5, "on the light's plane");
            let column = ((hit.x + 1.0) / 0.5).floor() as usize;
            let row = ((hit.y + 2.0) / 1.0).floor() as usize;
            assert_eq!(
                column + 4 * row,
                index as usize,
                "sample in its own stratum"
            );
        }
        assert!((total - l.color).abs().max_element() < 1e-6);
    }

    #[test]
    fn concentric_map_stays_in_the_disc_and_preserves_area() {
        // Equal-area: the fraction of a fine grid of the square landing within radius r is r^2.
        let n = 200;
        let mut inside_half = 0;
        for i in 0..n {
            for j in 0..n {
                let (x, y) =
                    concentric_disc((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
                let r2 = x * x + y * y;
                assert!(r2 <= 1.0 + 1e-5);
                inside_half += (r2 < 0.25) as u32;
            }
        }
        let fraction = inside_half as f32 / (n * n) as f32;
        assert!((fraction - 0.25).abs() < 0.01, "{fraction}");
    }

    #[test]
    fn cosine_directions_have_mean_cosine_two_thirds() {
        // E[cos] under the density cos / pi is 2/3; uniform directions would give 1/2.
        let normal = Vec3::new(0.3, -0.5, 0.8).normalize();
        let mut r = rng();
        let n = 64;
        let mut sum = 0.0;
        for index in 0..n * n {
            let (s, t) = stratum(index, n, &mut r);
            let d = cosine_direction(normal, s, t);
            assert!((d.length() - 1.0).abs() < 1e-4);
            assert!(d.dot(normal) >= -1e-6);
            sum += d.dot(normal);
        }
        let mean = sum / (n * n) as f32;
        assert!((mean - 2.0 / 3.0).abs() < 1e-3, "{mean}");
    }

    #[test]
    fn sphere_light_samples_land_on_its_near_side() {
        let l = Light {
            kind: LightKind::Sphere {
                center: Vec3::new(0.0, 0.0, 5.0),
                radius: 1.0,
                strata: 8,
                inverse_square: false,
            },
            color: Vec3::ONE,
            shadows: Shadows::Filtered,
        };
        let mut r = rng();
        let mut total = Vec3::ZERO;
        for index in 0..l.sample_count() {
            let s = l.sample(Vec3::ZERO, index, &mut r).unwrap();
            let on = s.direction * s.distance;
            assert!(((on - Vec3::new(0.0, 0.0, 5.0)).length() - 1.0).abs() < 1e-4);
            assert!(on.z <= 5.0, "the near hemisphere as seen from the point");
            total += s.intensity;
        }
        assert!((total - Vec3::ONE).abs().max_element() < 1e-5);
        // Inside the sphere the light comes from its centre.
        let s = l.sample(Vec3::new(0.0, 0.0, 4.5), 0, &mut r).unwrap();
        assert_eq!(s.direction, Vec3::Z);
    }
}
