//! The path tracer's light sources, and how next-event estimation picks and samples them.
//!
//! Every source is one [`Emitter`]:
//! - the scene's lights: point, spot and directional as delta lights (their intensity as in
//!   Whitted mode, falloff and cone included); rectangle, disc and sphere lights as surfaces
//!   that camera and bounce rays see, of radiance `color / area` on both sides of a rectangle or
//!   disc and `color / (π r²)` over a sphere, so that from far away each lights like the Whitted
//!   light of the same colour with `inverse_square: true` (the flag itself has no meaning here:
//!   area lights fall off as physics says). Ambient-occlusion lights are a Whitted device and
//!   give no light in path mode (the backdrop lights the scene instead).
//! - emissive shapes (an `emission`, constant or textured, on a sphere, disc, triangle, mesh
//!   triangle or convex polygon at the top level of the scene): sampled by area, spheres by the
//!   cone of directions they subtend; `emission` is their radiance. A textured emitter's sample
//!   (or one with holes: an alpha coverage) names its slot ([`EmitterSample::textured`]): the
//!   path tracer reads the texture at the sampled point, and 0 in a hole, as it does where a
//!   bounce ray hits the surface, so the density (by area, picked by an estimate of the
//!   texture's mean) is the same for both strategies. Other
//!   emissive shapes (boxes, transformed or instanced shapes) are found by bounce rays only.
//! - the backdrop: the uniform background, the sky gradient (uniform directions) and the
//!   environment image (texels by brightness x sin θ: a piecewise-constant 2-D distribution).
//!
//! A sample picks one emitter by power (a 1-D distribution over estimated emitted power) and
//! one point on it. The densities are solid-angle densities at the shaded point, the pick's
//! probability included, as multiple importance sampling needs.

use crate::accel::Accel;
use crate::background::{Backdrop, EnvironmentMap};
use crate::distribution::{Distribution1D, Distribution2D};
use crate::geometry::{orthonormal_basis, Aabb, Ray};
use crate::light::{concentric_disc, Light, LightKind, Shadows};
use crate::rng::Rng;
use crate::scene::Scene;
use crate::shape::Shape;
use crate::texture::mean::{mean_emission, shown_emission};
use glam::{Vec2, Vec3};
use std::f32::consts::{PI, TAU};

/// Marks an accel slot that is no emitter.
const NOT_EMITTER: u32 = u32::MAX;

/// A triangle of an emitting surface.
#[derive(Clone, Copy, Debug, PartialEq)]
struct EmittingTriangle {
    v0: Vec3,
    edge1: Vec3,
    edge2: Vec3,
    area: f32,
}

impl EmittingTriangle {
    fn new(v0: Vec3, v1: Vec3, v2: Vec3) -> EmittingTriangle {
        let (edge1, edge2) = (v1 - v0, v2 - v0);
        EmittingTriangle {
            v0,
            edge1,
            edge2,
            area: 0.5 * edge1.cross(edge2).length(),
        }
    }

    /// A uniform point (the square-root parametrisation).
    #[inline]
    fn point(&self, u: Vec2) -> Vec3 {
        let root = u.x.sqrt();
        let (b1, b2) = (1.0 - root, u.y * root);
        self.v0 + self.edge1 * b1 + self.edge2 * b2
    }
}

/// The geometry of an emitter that is a surface.
#[derive(Clone, Debug, PartialEq)]
enum Surface {
    /// Triangles (one, or a polygon's fan) picked by area; `normal` is the front side.
    Triangles {
        triangles: Vec<EmittingTriangle>,
        /// Cumulative areas, for picking a triangle.
        cumulative: Vec<f32>,
        normal: Vec3,
        area: f32,
    },
    Disc {
        center: Vec3,
        normal: Vec3,
        axis_u: Vec3,
        axis_v: Vec3,
        area: f32,
    },
    Sphere {
        center: Vec3,
        radius: f32,
    },
}

#[derive(Clone, Debug, PartialEq)]
enum Kind {
    /// A point, spot or directional light of `scene.lights`.
    Delta(usize),
    Surface {
        surface: Surface,
        radiance: Vec3,
        two_sided: bool,
    },
    Backdrop,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Emitter {
    kind: Kind,
}

/// One light sample seen from a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EmitterSample {
    /// Unit vector toward the light.
    pub direction: Vec3,
    /// Distance to the sampled point (infinite for the backdrop and directional light).
    pub distance: f32,
    /// Radiance arriving (intensity / d² for a delta light), before the shadow test.
    pub radiance: Vec3,
    /// Solid-angle density, pick probability included; for delta lights the pick probability.
    pub pdf: f32,
    pub delta: bool,
    /// Whether a shadow ray tests the way (a light with `shadows: none` skips it).
    pub shadows: Shadows,
    /// The accel slot of an emitter whose emission is textured or which has holes (an alpha
    /// coverage): `radiance` is the material's `emission` factor, and the radiance at the
    /// sampled point is what the integrator reads there (the texture; 0 in a hole).
    pub textured: Option<u32>,
}

/// An area light of `scene.lights` hit by a ray: where, and the emitter it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightHit {
    pub t: f32,
    pub emitter: u32,
    pub radiance: Vec3,
}

/// The emitters of a scene and the distribution that picks them.
pub struct Emitters {
    emitters: Vec<Emitter>,
    pick: Option<Distribution1D>,
    /// Emitter of each accel slot (emissive shapes), NOT_EMITTER otherwise.
    slot_emitter: Vec<u32>,
    /// The accel slot of each emitter whose emission is textured or which has holes,
    /// NOT_EMITTER otherwise.
    texture_slot: Vec<u32>,
    /// The area lights of `scene.lights`, which are no shapes: tested by every camera and bounce
    /// ray beside the BVH.
    area_lights: Vec<u32>,
    backdrop: Option<u32>,
    environment: Option<Distribution2D>,
    scene_radius: f32,
    /// Delta lights (indices in `scene.lights`) sampled at every vertex, outside the pick:
    /// picking a point light by a power estimate is a poor bet (one without falloff lights
    /// everything equally), and a few shadow rays cost less than the noise.
    always: Vec<usize>,
}

/// Scenes with at most this many point, spot and directional lights sample each of them at
/// every vertex; more go into the pick by power.
const ALWAYS_SAMPLED_DELTA_LIGHTS: usize = 8;

/// Power heuristic (β = 2) weight of a strategy with density `a` against one with `b`.
#[inline]
pub fn power_heuristic(a: f32, b: f32) -> f32 {
    let (a2, b2) = (a * a, b * b);
    if a2 + b2 > 0.0 {
        if a2.is_infinite() {
            return 1.0;
        }
        a2 / (a2 + b2)
    } else {
        0.0
    }
}

#[inline]
fn mean(c: Vec3) -> f32 {
    (c.x + c.y + c.z) / 3.0
}

impl Emitters {
    /// The emitters of a prepared scene: its lights, its emissive shapes (in accel slots) and
    /// its backdrop.
    pub fn new(scene: &Scene, accel: &Accel) -> Emitters {
        let bounds = accel
            .shapes()
            .iter()
            .map(Shape::bounds)
            .filter(Aabb::is_finite)
            .fold(Aabb::EMPTY, Aabb::union);
        let scene_radius = if bounds.is_empty() {
            1.0
        } else {
            (0.5f32 * bounds.extent().length()).max(1e-3)
        };
        let mut emitters = Vec::new();
        let mut power = Vec::new();
        let mut area_lights = Vec::new();
        let mut always = Vec::new();
        let delta_lights = scene
            .lights
            .iter()
            .filter(|l| {
                matches!(
                    l.kind,
                    LightKind::Point { .. } | LightKind::Spot(_) | LightKind::Directional { .. }
                )
            })
            .count();
        for (index, light) in scene.lights.iter().enumerate() {
            let Some((emitter, watts)) = light_emitter(index, light, scene_radius) else {
                continue;
            };
            if matches!(emitter.kind, Kind::Delta(_)) && delta_lights <= ALWAYS_SAMPLED_DELTA_LIGHTS
            {
                always.push(index);
                continue;
            }
            if matches!(emitter.kind, Kind::Surface { .. }) {
                area_lights.push(emitters.len() as u32);
            }
            emitters.push(emitter);
            power.push(watts);
        }
        let mut slot_emitter = vec![NOT_EMITTER; accel.shapes().len()];
        let mut texture_slot = Vec::new();
        // Each emission texture's mean, once per material (an image's is a sum of its texels).
        let mut whole_means: Vec<Option<Vec3>> = vec![None; scene.materials.len()];
        for (slot, shape) in accel.shapes().iter().enumerate() {
            let scene_index = accel.scene_index(slot);
            let Some((m, material)) = scene
                .material_of_shape(scene_index)
                .and_then(|m| Some((m as usize, scene.materials.get(m as usize)?)))
            else {
                continue;
            };
            let texture = material.textures.as_ref().and_then(|t| t.emission.as_ref());
            if material.emission.max_element() <= 0.0 && texture.is_none() {
                continue;
            }
            let Some(surface) = shape_surface(shape) else {
                continue;
            };
            let two_sided = !material.one_sided_emission;
            // The texture's mean over what the shape shows of it (glTF's emissiveTexture,
            // factor baked in), else the factor: only the pick's odds depend on it.
            let radiance = match texture {
                None => material.emission,
                Some(texture) => {
                    let whole = *whole_means[m].get_or_insert_with(|| mean_emission(texture));
                    match shape {
                        Shape::Triangle(t) => t.uvs().map_or(whole, |uvs| {
                            shown_emission(t.vertices(), uvs, texture, whole)
                        }),
                        _ => whole,
                    }
                }
            };
            let watts = surface_area(&surface)
                * PI
                * mean(radiance).max(1e-3 * mean(material.emission))
                * if two_sided { 2.0 } else { 1.0 };
            slot_emitter[slot] = emitters.len() as u32;
            texture_slot.resize(emitters.len(), NOT_EMITTER);
            // Holes (an alpha coverage) emit nothing: the integrator reads such an emitter at
            // the sampled point too, as it reads a texture.
            if texture.is_some() || material.has_coverage() {
                texture_slot.push(slot as u32);
            }
            emitters.push(Emitter {
                kind: Kind::Surface {
                    surface,
                    radiance: material.emission,
                    two_sided,
                },
            });
            power.push(watts);
        }
        let (backdrop_power, environment) = backdrop_power(scene, scene_radius);
        let backdrop = (backdrop_power > 0.0).then(|| {
            emitters.push(Emitter {
                kind: Kind::Backdrop,
            });
            power.push(backdrop_power);
            emitters.len() as u32 - 1
        });
        Emitters {
            pick: Distribution1D::new(&power),
            emitters,
            slot_emitter,
            texture_slot,
            area_lights,
            backdrop,
            environment,
            scene_radius,
            always,
        }
    }

    /// The delta lights sampled at every vertex ([`Emitters::sample_always`]).
    #[inline]
    pub fn always_count(&self) -> usize {
        self.always.len()
    }

    /// Delta light `i` of those sampled at every vertex, seen from `point` (pdf 1).
    #[inline]
    pub fn sample_always(&self, scene: &Scene, point: Vec3, i: usize) -> Option<EmitterSample> {
        let light = &scene.lights[*self.always.get(i)?];
        delta_sample(light, point)
    }

    pub fn is_empty(&self) -> bool {
        self.emitters.is_empty()
    }

    /// The emitter an accel slot is, when it is an emissive shape light sampling can reach.
    #[inline]
    pub fn of_slot(&self, slot: u32) -> Option<u32> {
        match self.slot_emitter.get(slot as usize) {
            Some(&e) if e != NOT_EMITTER => Some(e),
            _ => None,
        }
    }

    /// The backdrop is sampled as a light.
    pub fn has_backdrop(&self) -> bool {
        self.backdrop.is_some()
    }

    /// One emitter picked by power, and a point on it, seen from `point`.
    #[inline]
    pub fn sample(
        &self,
        scene: &Scene,
        point: Vec3,
        u_pick: f32,
        u: Vec2,
    ) -> Option<EmitterSample> {
        let pick = self.pick.as_ref()?;
        let (index, _) = pick.sample_discrete(u_pick);
        let probability = pick.probability(index);
        if !(probability > 0.0) {
            return None;
        }
        let mut sample = match &self.emitters[index].kind {
            Kind::Delta(light) => delta_sample(&scene.lights[*light], point)?,
            Kind::Surface {
                surface,
                radiance,
                two_sided,
            } => sample_surface(surface, *radiance, *two_sided, point, u)?,
            Kind::Backdrop => self.sample_backdrop(scene, u)?,
        };
        sample.pdf *= probability;
        sample.textured = match self.texture_slot.get(index) {
            Some(&slot) if slot != NOT_EMITTER => Some(slot),
            _ => None,
        };
        Some(sample)
    }

    /// The density light sampling gives the direction from `origin` to `on_light` on emitter
    /// `emitter` (a surface), pick probability included; `light_normal` is the surface's.
    #[inline]
    pub fn pdf_surface(
        &self,
        emitter: u32,
        origin: Vec3,
        on_light: Vec3,
        light_normal: Vec3,
    ) -> f32 {
        let Some(pick) = &self.pick else {
            return 0.0;
        };
        let Some(Emitter {
            kind: Kind::Surface { surface, .. },
        }) = self.emitters.get(emitter as usize)
        else {
            return 0.0;
        };
        pick.probability(emitter as usize) * surface_pdf(surface, origin, on_light, light_normal)
    }

    /// The density light sampling gives a ray leaving the scene in `direction`.
    #[inline]
    pub fn pdf_backdrop(&self, scene: &Scene, direction: Vec3) -> f32 {
        let (Some(pick), Some(index)) = (&self.pick, self.backdrop) else {
            return 0.0;
        };
        pick.probability(index as usize) * self.backdrop_density(scene, direction)
    }

    /// The nearest area light of `scene.lights` along the ray before `t_max`.
    #[inline]
    pub fn hit_area_light(&self, ray: &Ray, t_max: f32) -> Option<LightHit> {
        let mut best: Option<LightHit> = None;
        for &index in &self.area_lights {
            let Kind::Surface {
                surface, radiance, ..
            } = &self.emitters[index as usize].kind
            else {
                continue;
            };
            let limit = best.map_or(t_max, |b| b.t);
            if let Some(t) = intersect_surface(surface, ray, limit) {
                best = Some(LightHit {
                    t,
                    emitter: index,
                    radiance: *radiance,
                });
            }
        }
        best
    }

    /// The normal of an area light's surface at a point on it (its front; spheres outward).
    pub fn surface_normal(&self, emitter: u32, point: Vec3) -> Vec3 {
        match &self.emitters.get(emitter as usize).map(|e| &e.kind) {
            Some(Kind::Surface { surface, .. }) => match surface {
                Surface::Triangles { normal, .. } => *normal,
                Surface::Disc { normal, .. } => *normal,
                Surface::Sphere { center, .. } => (point - *center).normalize_or_zero(),
            },
            _ => Vec3::Z,
        }
    }

    fn sample_backdrop(&self, scene: &Scene, u: Vec2) -> Option<EmitterSample> {
        let (direction, pdf) = match (&scene.backdrop, &self.environment) {
            (Backdrop::Environment(map), Some(distribution)) => {
                let (uv, density) = distribution.sample(u);
                let (direction, sin_theta) = environment_direction(map, uv);
                if !(sin_theta > 0.0) || !(density > 0.0) {
                    return None;
                }
                (direction, density / (2.0 * PI * PI * sin_theta))
            }
            _ => (uniform_sphere(u), 1.0 / (4.0 * PI)),
        };
        Some(EmitterSample {
            direction,
            distance: f32::INFINITY,
            radiance: scene.background_in(direction),
            pdf,
            delta: false,
            shadows: Shadows::Filtered,
            textured: None,
        })
    }

    fn backdrop_density(&self, scene: &Scene, direction: Vec3) -> f32 {
        match (&scene.backdrop, &self.environment) {
            (Backdrop::Environment(map), Some(distribution)) => {
                let (u, v) = map.uv(direction);
                let sin_theta = (v * PI).sin();
                if !(sin_theta > 0.0) {
                    return 0.0;
                }
                distribution.density(Vec2::new(u.rem_euclid(1.0), v)) / (2.0 * PI * PI * sin_theta)
            }
            _ => 1.0 / (4.0 * PI),
        }
    }

    /// Half the diagonal of the scene's bounds (for the power of distant lights).
    pub fn scene_radius(&self) -> f32 {
        self.scene_radius
    }
}

/// A point, spot or directional light seen from `point`.
#[inline]
fn delta_sample(light: &Light, point: Vec3) -> Option<EmitterSample> {
    // The light's own sampler needs a stream only for area lights, which are not delta
    // lights: this one is never read.
    let mut unused = Rng::new(0, 0);
    let s = light.sample(point, 0, &mut unused)?;
    Some(EmitterSample {
        direction: s.direction,
        distance: s.distance,
        radiance: s.intensity,
        pdf: 1.0,
        delta: true,
        shadows: light.shadows,
        textured: None,
    })
}

/// A uniform direction on the sphere.
#[inline]
fn uniform_sphere(u: Vec2) -> Vec3 {
    let z = 1.0 - 2.0 * u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = TAU * u.y;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// The direction of environment image coordinates (u, v) (the inverse of
/// [`EnvironmentMap::uv`]) and sin θ there.
#[inline]
fn environment_direction(map: &EnvironmentMap, uv: Vec2) -> (Vec3, f32) {
    let phi = (uv.x - 0.5) * TAU;
    let theta = uv.y * PI;
    let (sin_theta, cos_theta) = theta.sin_cos();
    let direction = map.right * (sin_theta * phi.sin())
        + map.up * cos_theta
        + map.front * (sin_theta * phi.cos());
    (direction.normalize_or_zero(), sin_theta)
}

/// The backdrop's estimated power and, for an environment image, its sampling distribution.
fn backdrop_power(scene: &Scene, radius: f32) -> (f32, Option<Distribution2D>) {
    // A disc of the scene's radius receiving the mean radiance from every direction.
    let disc = 4.0 * PI * PI * radius * radius;
    match &scene.backdrop {
        Backdrop::Uniform => (disc * mean(scene.background), None),
        Backdrop::Sky(sky) => (
            disc * mean((sky.zenith + 2.0 * sky.horizon + sky.nadir) * 0.25),
            None,
        ),
        Backdrop::Environment(map) => {
            let (w, h) = (map.width as usize, map.height as usize);
            if w == 0 || h == 0 || map.pixels.len() != w * h {
                return (0.0, None);
            }
            // Each texel's brightness, widened by its neighbours' (the lookup is bilinear, so
            // light leaks a texel beyond a bright one), times sin θ of its row.
            let mut weights = vec![0.0f32; w * h];
            let mut total = 0.0f64;
            for y in 0..h {
                let sin_theta = ((y as f32 + 0.5) / h as f32 * PI).sin();
                for x in 0..w {
                    let mut brightest = 0.0f32;
                    for dy in [-1i64, 0, 1] {
                        let yy = (y as i64 + dy).clamp(0, h as i64 - 1) as usize;
                        for dx in [-1i64, 0, 1] {
                            let xx = (x as i64 + dx).rem_euclid(w as i64) as usize;
                            brightest = brightest.max(mean(map.pixels[yy * w + xx]));
                        }
                    }
                    let value = if brightest.is_finite() {
                        brightest.max(0.0)
                    } else {
                        0.0
                    };
                    weights[y * w + x] = value * sin_theta;
                    total += (mean(map.pixels[y * w + x]).max(0.0) * sin_theta) as f64;
                }
            }
            // The mean radiance over the sphere: texels weighted by their solid angle.
            let mean_radiance = total as f32 * map.intensity / (w * h) as f32 * (PI / 2.0);
            (disc * mean_radiance, Distribution2D::new(&weights, w))
        }
    }
}

/// A scene light as an emitter, with its estimated power; None for ambient occlusion.
fn light_emitter(index: usize, light: &Light, radius: f32) -> Option<(Emitter, f32)> {
    let intensity = mean(light.color);
    let delta = |watts: f32| {
        Some((
            Emitter {
                kind: Kind::Delta(index),
            },
            watts,
        ))
    };
    let surface = |surface: Surface| {
        let area = surface_area(&surface);
        if !(area > 0.0) {
            return None;
        }
        let radiance = light.color / area;
        Some((
            Emitter {
                kind: Kind::Surface {
                    surface,
                    radiance,
                    two_sided: true,
                },
            },
            2.0 * PI * intensity,
        ))
    };
    match &light.kind {
        LightKind::Point { .. } => delta(4.0 * PI * intensity),
        LightKind::Spot(spot) => {
            delta(2.0 * PI * intensity * (1.0 - 0.5 * (spot.cos_inner + spot.cos_outer)))
        }
        LightKind::Directional { .. } => delta(PI * radius * radius * intensity),
        LightKind::Rectangle {
            corner,
            edge_u,
            edge_v,
            ..
        } => surface(triangles_surface(&[
            EmittingTriangle::new(*corner, *corner + *edge_u, *corner + *edge_u + *edge_v),
            EmittingTriangle::new(*corner, *corner + *edge_u + *edge_v, *corner + *edge_v),
        ])?),
        LightKind::Disc {
            center,
            axis_u,
            axis_v,
            ..
        } => {
            let radius = axis_u.length();
            let normal = axis_u.cross(*axis_v).normalize_or_zero();
            surface(Surface::Disc {
                center: *center,
                normal,
                axis_u: *axis_u,
                axis_v: *axis_v,
                area: PI * radius * radius,
            })
        }
        LightKind::Sphere { center, radius, .. } => {
            let sphere = Surface::Sphere {
                center: *center,
                radius: *radius,
            };
            // Radiance color / (π r²): a sphere of it sends intensity `color` every way.
            let area = PI * radius * radius;
            (area > 0.0).then(|| {
                (
                    Emitter {
                        kind: Kind::Surface {
                            surface: sphere,
                            radiance: light.color / area,
                            two_sided: false,
                        },
                    },
                    4.0 * PI * intensity,
                )
            })
        }
        LightKind::AmbientOcclusion { .. } => None,
    }
}

fn triangles_surface(triangles: &[EmittingTriangle]) -> Option<Surface> {
    let triangles: Vec<EmittingTriangle> =
        triangles.iter().copied().filter(|t| t.area > 0.0).collect();
    let first = triangles.first()?;
    let normal = first.edge1.cross(first.edge2).normalize_or_zero();
    let mut cumulative = Vec::with_capacity(triangles.len());
    let mut area = 0.0;
    for t in &triangles {
        area += t.area;
        cumulative.push(area);
    }
    Some(Surface::Triangles {
        triangles,
        cumulative,
        normal,
        area,
    })
}

/// The surface of an emissive shape light sampling can sample; None for the others.
fn shape_surface(shape: &Shape) -> Option<Surface> {
    match shape {
        Shape::Triangle(t) => {
            let [a, b, c] = t.vertices();
            triangles_surface(&[EmittingTriangle::new(a, b, c)])
        }
        Shape::Sphere(s) if !s.inside_only => Some(Surface::Sphere {
            center: s.center,
            radius: s.radius,
        }),
        Shape::Disc(d) if d.inner_radius == 0.0 => {
            let (u, v) = orthonormal_basis(d.normal);
            Some(Surface::Disc {
                center: d.center,
                normal: d.normal,
                axis_u: u * d.radius,
                axis_v: v * d.radius,
                area: PI * d.radius * d.radius,
            })
        }
        Shape::Polygon(p) if is_convex(p.vertices(), p.normal) => {
            let v = p.vertices();
            let fan: Vec<EmittingTriangle> = (1..v.len() - 1)
                .map(|i| EmittingTriangle::new(v[0], v[i], v[i + 1]))
                .collect();
            let mut surface = triangles_surface(&fan)?;
            if let Surface::Triangles { normal, .. } = &mut surface {
                *normal = p.normal;
            }
            Some(surface)
        }
        _ => None,
    }
}

/// Every turn of the polygon goes the same way about its normal.
fn is_convex(vertices: &[Vec3], normal: Vec3) -> bool {
    let n = vertices.len();
    if n < 3 {
        return false;
    }
    (0..n).all(|i| {
        let (a, b, c) = (vertices[i], vertices[(i + 1) % n], vertices[(i + 2) % n]);
        (b - a).cross(c - b).dot(normal) >= 0.0
    })
}

fn surface_area(surface: &Surface) -> f32 {
    match surface {
        Surface::Triangles { area, .. } | Surface::Disc { area, .. } => *area,
        Surface::Sphere { radius, .. } => 4.0 * PI * radius * radius,
    }
}

/// Solid-angle density at `origin` of a uniform area sample at `on_light` with normal `normal`.
#[inline]
fn area_to_solid_angle(origin: Vec3, on_light: Vec3, normal: Vec3, area: f32) -> f32 {
    let to = on_light - origin;
    let distance_squared = to.length_squared();
    let cosine = normal.dot(to).abs() / distance_squared.sqrt();
    if !(cosine > 0.0) || !(area > 0.0) {
        return 0.0;
    }
    distance_squared / (cosine * area)
}

/// The cone a sphere subtends from `origin`: cos of its half-angle, None from inside.
#[inline]
fn sphere_cone(center: Vec3, radius: f32, origin: Vec3) -> Option<f32> {
    let distance_squared = (center - origin).length_squared();
    let sin2 = radius * radius / distance_squared;
    (sin2 < 1.0).then(|| (1.0 - sin2).max(0.0).sqrt())
}

#[inline]
fn surface_pdf(surface: &Surface, origin: Vec3, on_light: Vec3, normal: Vec3) -> f32 {
    match surface {
        Surface::Triangles { area, .. } | Surface::Disc { area, .. } => {
            area_to_solid_angle(origin, on_light, normal, *area)
        }
        Surface::Sphere { center, radius } => match sphere_cone(*center, *radius, origin) {
            Some(cos_max) => 1.0 / (TAU * (1.0 - cos_max)).max(f32::MIN_POSITIVE),
            None => area_to_solid_angle(origin, on_light, normal, 4.0 * PI * radius * radius),
        },
    }
}

/// A point on an emitting surface seen from `point`, with the radiance it sends there.
#[inline]
fn sample_surface(
    surface: &Surface,
    radiance: Vec3,
    two_sided: bool,
    point: Vec3,
    u: Vec2,
) -> Option<EmitterSample> {
    let (on_light, normal, pdf) = match surface {
        Surface::Triangles {
            triangles,
            cumulative,
            normal,
            area,
        } => {
            let target = u.x * area;
            let index = cumulative
                .partition_point(|&c| c < target)
                .min(triangles.len() - 1);
            let start = if index == 0 {
                0.0
            } else {
                cumulative[index - 1]
            };
            let within = ((target - start) / triangles[index].area).clamp(0.0, 1.0);
            let on_light = triangles[index].point(Vec2::new(within, u.y));
            (
                on_light,
                *normal,
                area_to_solid_angle(point, on_light, *normal, *area),
            )
        }
        Surface::Disc {
            center,
            normal,
            axis_u,
            axis_v,
            area,
        } => {
            let (x, y) = concentric_disc(u.x, u.y);
            let on_light = *center + *axis_u * x + *axis_v * y;
            (
                on_light,
                *normal,
                area_to_solid_angle(point, on_light, *normal, *area),
            )
        }
        Surface::Sphere { center, radius } => {
            let Some(cos_max) = sphere_cone(*center, *radius, point) else {
                // From inside: uniform over the surface.
                let on_light = *center + uniform_sphere(u) * *radius;
                let normal = (on_light - *center) / *radius;
                return finish(
                    point,
                    on_light,
                    normal,
                    radiance,
                    true,
                    area_to_solid_angle(point, on_light, normal, 4.0 * PI * radius * radius),
                );
            };
            let to_center = *center - point;
            let distance = to_center.length();
            let w = to_center / distance;
            let cos_theta = 1.0 - u.x * (1.0 - cos_max);
            let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
            let phi = TAU * u.y;
            let (a, b) = orthonormal_basis(w);
            let direction =
                (a * (sin_theta * phi.cos()) + b * (sin_theta * phi.sin()) + w * cos_theta)
                    .normalize();
            let along = distance * cos_theta;
            let discriminant =
                (radius * radius - distance * distance * sin_theta * sin_theta).max(0.0);
            let t = (along - discriminant.sqrt()).max(0.0);
            let on_light = point + direction * t;
            let normal = (on_light - *center).normalize_or_zero();
            (
                on_light,
                normal,
                1.0 / (TAU * (1.0 - cos_max)).max(f32::MIN_POSITIVE),
            )
        }
    };
    finish(point, on_light, normal, radiance, two_sided, pdf)
}

#[inline]
fn finish(
    point: Vec3,
    on_light: Vec3,
    normal: Vec3,
    radiance: Vec3,
    two_sided: bool,
    pdf: f32,
) -> Option<EmitterSample> {
    let to = on_light - point;
    let distance = to.length();
    if !(distance > 0.0) || !(pdf > 0.0) || !pdf.is_finite() {
        return None;
    }
    let direction = to / distance;
    // A one-sided emitter seen from behind sends nothing.
    if !two_sided && normal.dot(direction) >= 0.0 {
        return None;
    }
    Some(EmitterSample {
        direction,
        distance,
        radiance,
        pdf,
        delta: false,
        shadows: Shadows::Filtered,
        textured: None,
    })
}

/// The nearest crossing of an area light's surface along the ray within (t_min, t_max).
#[inline]
fn intersect_surface(surface: &Surface, ray: &Ray, t_max: f32) -> Option<f32> {
    let in_range = |t: f32| (t > ray.t_min && t < t_max).then_some(t);
    match surface {
        Surface::Triangles {
            triangles, normal, ..
        } => {
            let denominator = normal.dot(ray.direction);
            if denominator == 0.0 {
                return None;
            }
            let first = triangles.first()?;
            let t = in_range(normal.dot(first.v0 - ray.origin) / denominator)?;
            let p = ray.at(t);
            triangles
                .iter()
                .any(|tri| inside_triangle(tri, p, *normal))
                .then_some(t)
        }
        Surface::Disc {
            center,
            normal,
            axis_u,
            ..
        } => {
            let denominator = normal.dot(ray.direction);
            if denominator == 0.0 {
                return None;
            }
            let t = in_range(normal.dot(*center - ray.origin) / denominator)?;
            ((ray.at(t) - *center).length_squared() <= axis_u.length_squared()).then_some(t)
        }
        Surface::Sphere { center, radius } => {
            let oc = ray.origin - *center;
            let b = oc.dot(ray.direction);
            let c = oc.length_squared() - radius * radius;
            let discriminant = b * b - c;
            if discriminant < 0.0 {
                return None;
            }
            let root = discriminant.sqrt();
            in_range(-b - root).or_else(|| in_range(-b + root))
        }
    }
}

#[inline]
fn inside_triangle(t: &EmittingTriangle, p: Vec3, normal: Vec3) -> bool {
    let (a, b, c) = (t.v0, t.v0 + t.edge1, t.v0 + t.edge2);
    let side = |from: Vec3, to: Vec3| (to - from).cross(p - from).dot(normal) >= 0.0;
    let s = [side(a, b), side(b, c), side(c, a)];
    s.iter().all(|&x| x) || s.iter().all(|&x| !x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// Area sampling of a triangle and a disc, and cone sampling of a sphere, each integrate
    /// their pdf's reciprocal to the solid angle they subtend: a unit square at distance 1 along
    /// its normal, centred, subtends 4 asin(1/(sqrt(1+1/4)^2... checked numerically against a
    /// fine direct quadrature; a sphere of radius r at distance d subtends 2π(1 - sqrt(1 - r²/d²)).
    #[test]
    fn sampled_densities_integrate_to_the_solid_angle() {
        let mut rng = Rng::new(3, 4);
        let origin = Vec3::new(0.0, 0.0, 0.0);
        let sphere = Surface::Sphere {
            center: Vec3::new(0.0, 0.0, 3.0),
            radius: 1.0,
        };
        let exact = TAU * (1.0 - (1.0f32 - 1.0 / 9.0).sqrt());
        let n = 20_000;
        let mut total = 0.0f64;
        for _ in 0..n {
            let s = sample_surface(
                &sphere,
                Vec3::ONE,
                false,
                origin,
                Vec2::new(rng.next_f32(), rng.next_f32()),
            )
            .unwrap();
            total += 1.0 / s.pdf as f64;
        }
        assert!(((total / n as f64) as f32 - exact).abs() < 1e-3 * exact);
        // A square of side 2 at distance 1: solid angle 4 asin(1/3) · ... by quadrature.
        let square = triangles_surface(&[
            EmittingTriangle::new(
                Vec3::new(-1.0, -1.0, 1.0),
                Vec3::new(1.0, -1.0, 1.0),
                Vec3::new(1.0, 1.0, 1.0),
            ),
            EmittingTriangle::new(
                Vec3::new(-1.0, -1.0, 1.0),
                Vec3::new(1.0, 1.0, 1.0),
                Vec3::new(-1.0, 1.0, 1.0),
            ),
        ])
        .unwrap();
        // The solid angle of a 2a x 2b rectangle at distance d: 4 asin(ab / sqrt((a²+d²)(b²+d²))).
        let exact = 4.0 * (1.0f32 / 2.0).asin();
        let mut total = 0.0f64;
        for _ in 0..n {
            let s = sample_surface(
                &square,
                Vec3::ONE,
                true,
                origin,
                Vec2::new(rng.next_f32(), rng.next_f32()),
            )
            .unwrap();
            total += 1.0 / s.pdf as f64;
        }
        let estimate = (total / n as f64) as f32;
        assert!(
            (estimate - exact).abs() < 0.02 * exact,
            "{estimate} vs {exact}"
        );
    }

    /// A ray through a rectangle light hits it at the plane's distance; past its edge it misses.
    #[test]
    fn area_light_surfaces_are_hit_where_they_are() {
        let square = triangles_surface(&[
            EmittingTriangle::new(
                Vec3::new(-1.0, -1.0, 2.0),
                Vec3::new(1.0, -1.0, 2.0),
                Vec3::new(1.0, 1.0, 2.0),
            ),
            EmittingTriangle::new(
                Vec3::new(-1.0, -1.0, 2.0),
                Vec3::new(1.0, 1.0, 2.0),
                Vec3::new(-1.0, 1.0, 2.0),
            ),
        ])
        .unwrap();
        let hit = intersect_surface(
            &square,
            &Ray::new(Vec3::new(0.5, -0.5, 0.0), Vec3::Z),
            f32::INFINITY,
        );
        assert!((hit.unwrap() - 2.0).abs() < 1e-6);
        assert!(intersect_surface(
            &square,
            &Ray::new(Vec3::new(1.5, 0.0, 0.0), Vec3::Z),
            f32::INFINITY
        )
        .is_none());
        assert!(intersect_surface(&square, &Ray::new(Vec3::ZERO, Vec3::Z), 1.5).is_none());
    }

    #[test]
    fn power_heuristic_weights_sum_to_one() {
        for (a, b) in [(1.0f32, 1.0f32), (0.2, 3.0), (5.0, 0.0)] {
            assert!((power_heuristic(a, b) + power_heuristic(b, a) - 1.0).abs() < 1e-6);
        }
        assert_eq!(power_heuristic(0.0, 0.0), 0.0);
    }
}
