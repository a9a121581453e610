//! Whitted shading: ambient + Lambert diffuse + Phong highlights for each visible light, hard
//! shadows, recursive mirror reflection and refraction (Snell's law; total internal reflection
//! sends the transmitted weight into the reflection ray).
//!
//! The SPD protocol's rules hold exactly: every ray hitting a reflective or transmitting surface
//! below the depth limit spawns a reflection ray; every ray hitting a transmitting surface spawns a
//! refraction ray unless total internal reflection occurs; no shadow ray is cast toward a light the
//! (viewer-facing) normal turns away from. All surfaces are hit from both sides; normals are
//! turned toward the incoming ray, and a ray is entering a transmitting solid when it meets the
//! outward side.

use crate::accel::{Accel, Hit};
use crate::geometry::{offset_origin, offset_scale, Ray};
use crate::material::Material;
use crate::scene::Scene;
use crate::shape::Surface;
use crate::stats::RayStats;
use glam::Vec3;

/// What the pixel-centre eye ray saw first (for the AOVs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FirstHit {
    pub depth: f32,
    pub normal: Vec3,
    pub albedo: Vec3,
    pub id: f32,
}

impl FirstHit {
    pub const BACKGROUND: FirstHit = FirstHit {
        depth: f32::INFINITY,
        normal: Vec3::ZERO,
        albedo: Vec3::ZERO,
        id: -1.0,
    };
}

/// Per-tile tracing state: the statistics and the shadow cache. The cache holds, for each light
/// and for eye-ray hits versus deeper hits, the primitive that last blocked a shadow ray; it is
/// tested first, since neighbouring shadow rays are usually blocked by the same object. Starting
/// empty in every tile keeps the counts independent of scheduling.
pub struct Context {
    pub stats: RayStats,
    shadow_cache: Vec<u32>,
}

const NO_OCCLUDER: u32 = u32::MAX;

pub struct Integrator<'a> {
    pub scene: &'a Scene,
    pub accel: &'a Accel,
    /// Material of each accel slot.
    material: Vec<&'a Material>,
    max_depth: u32,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum RayKind {
    Eye,
    Reflection,
    Refraction,
}

fn reflect(d: Vec3, n: Vec3) -> Vec3 {
    d - n * (2.0 * d.dot(n))
}

/// Refraction of unit `d` through unit `n` (facing against d) with eta = n_from / n_to; None on
/// total internal reflection.
fn refract(d: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    let cos_i = -d.dot(n);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some((d * eta + n * (eta * cos_i - cos_t)).normalize())
}

impl<'a> Integrator<'a> {
    pub fn new(scene: &'a Scene, accel: &'a Accel, max_depth: u32) -> Self {
        let material = accel
            .scene_index
            .iter()
            .map(|&i| &scene.materials[scene.shape_material[i as usize] as usize])
            .collect();
        Integrator {
            scene,
            accel,
            material,
            max_depth,
        }
    }

    /// The material at a hit: the primitive's, or for a shape inside an instance the shape's own
    /// when it has one.
    #[inline]
    fn material_of(&self, hit: &Hit) -> &'a Material {
        match self.accel.shapes[hit.primitive as usize].part_material(hit.part) {
            Some(index) => &self.scene.materials[index as usize],
            None => self.material[hit.primitive as usize],
        }
    }

    /// A fresh tracing context (one per tile).
    pub fn context(&self) -> Context {
        Context {
            stats: RayStats::default(),
            shadow_cache: vec![NO_OCCLUDER; 2 * self.scene.lights.len()],
        }
    }

    /// Radiance along an eye ray.
    pub fn eye(&self, ray: &Ray, context: &mut Context) -> Vec3 {
        context.stats.eye_rays += 1;
        self.trace(ray, 1, RayKind::Eye, context)
    }

    /// Is the shadow ray toward light `light` blocked? Tries the cached occluder first.
    #[inline]
    fn shadowed(&self, shadow: &Ray, light: usize, depth: u32, context: &mut Context) -> bool {
        let key = 2 * light + (depth > 1) as usize;
        let cached = context.shadow_cache[key];
        if cached != NO_OCCLUDER {
            context.stats.intersection_tests += 1;
            if self.accel.shapes[cached as usize].occluded(shadow) {
                context.stats.intersection_hits += 1;
                return true;
            }
        }
        match self.accel.occluder(shadow, &mut context.stats) {
            Some(slot) => {
                context.shadow_cache[key] = slot;
                true
            }
            None => false,
        }
    }

    /// AOV values for the eye ray (not counted in the statistics).
    pub fn first_hit(&self, ray: &Ray) -> FirstHit {
        let mut scratch = RayStats::default();
        match self.accel.intersect(ray, &mut scratch) {
            None => FirstHit::BACKGROUND,
            Some(hit) => {
                let shape = &self.accel.shapes[hit.primitive as usize];
                let surface = shape.surface(ray, &hit.local());
                let facing = if surface.shading_normal.dot(ray.direction) > 0.0 {
                    -surface.shading_normal
                } else {
                    surface.shading_normal
                };
                let scene_index = self.accel.scene_index[hit.primitive as usize] as usize;
                FirstHit {
                    depth: hit.t,
                    normal: facing,
                    albedo: self.material_of(&hit).color,
                    id: self.scene.shape_id[scene_index] as f32,
                }
            }
        }
    }

    fn trace(&self, ray: &Ray, depth: u32, kind: RayKind, context: &mut Context) -> Vec3 {
        let Some(hit) = self.accel.intersect(ray, &mut context.stats) else {
            return self.scene.background_in(ray.direction);
        };
        if kind == RayKind::Eye {
            context.stats.eye_hits += 1;
        }
        let surface = self.accel.shapes[hit.primitive as usize].surface(ray, &hit.local());
        let color = self.shade(ray, &hit, &surface, depth, context);
        // Directions are unit, so t is the distance through the fog.
        self.scene.fog.apply(color, hit.t)
    }

    fn shade(
        &self,
        ray: &Ray,
        hit: &Hit,
        surface: &Surface,
        depth: u32,
        context: &mut Context,
    ) -> Vec3 {
        let material = self.material_of(hit);
        let d = ray.direction;
        let entering = surface.geometric_normal.dot(d) < 0.0;
        let (geometric, shading) = if entering {
            (surface.geometric_normal, surface.shading_normal)
        } else {
            (-surface.geometric_normal, -surface.shading_normal)
        };
        let point = surface.point;
        let scale = offset_scale(point, ray, hit.t);
        let diffuse = material.color * material.diffuse;
        let mut color = self.scene.ambient * diffuse;

        for (light_index, light) in self.scene.lights.iter().enumerate() {
            let Some((to_light, distance, intensity)) = light.illuminate(point) else {
                continue;
            };
            let cosine = shading.dot(to_light);
            if cosine <= 0.0 {
                continue; // the normal faces away: no shadow ray (protocol rule 10)
            }
            context.stats.shadow_rays += 1;
            let origin = offset_origin(point, geometric, to_light, scale);
            let shadow = Ray::with_range(origin, to_light, 0.0, distance * (1.0 - 1e-5));
            if self.shadowed(&shadow, light_index, depth, context) {
                continue;
            }
            let mut contribution = diffuse * cosine;
            if material.specular > 0.0 {
                let highlight = reflect(-to_light, shading).dot(-d);
                if highlight > 0.0 {
                    contribution +=
                        Vec3::splat(material.specular * highlight.powf(material.shininess));
                }
            }
            color += intensity * contribution;
        }

        if depth >= self.max_depth || !material.spawns_reflection() {
            return color;
        }
        let mut reflection_weight = material.reflection;
        if material.transmission > 0.0 {
            let eta = if entering {
                1.0 / material.ior
            } else {
                material.ior
            };
            match refract(d, shading, eta) {
                Some(direction) => {
                    context.stats.refraction_rays += 1;
                    let origin = offset_origin(point, geometric, direction, scale);
                    let refracted = Ray::new(origin, direction);
                    color += material.transmission
                        * self.trace(&refracted, depth + 1, RayKind::Refraction, context);
                }
                None => reflection_weight += material.transmission,
            }
        }
        context.stats.reflection_rays += 1;
        let mut direction = reflect(d, shading);
        if direction.dot(geometric) <= 0.0 {
            // An interpolated normal can send the mirror ray into the surface; use the true one.
            direction = reflect(d, geometric);
        }
        let origin = offset_origin(point, geometric, direction, scale);
        let reflected = Ray::new(origin, direction);
        let incoming = self.trace(&reflected, depth + 1, RayKind::Reflection, context);
        color + reflection_weight * incoming
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snell_and_total_internal_reflection() {
        let n = Vec3::Y;
        let d = Vec3::new(1.0, -1.0, 0.0).normalize();
        let t = refract(d, n, 1.0 / 1.5).unwrap();
        let sin_i = d.x;
        let sin_t = t.x;
        assert!((sin_i - 1.5 * sin_t).abs() < 1e-6, "n1 sin i = n2 sin t");
        assert!(t.y < 0.0);
        // Leaving glass at 45 degrees: critical angle is 41.8 degrees, so total internal reflection.
        assert!(refract(d, n, 1.5).is_none());
        // Straight through at normal incidence.
        assert!((refract(-Vec3::Y, n, 1.0 / 1.5).unwrap() - -Vec3::Y).length() < 1e-6);
    }

    #[test]
    fn mirror_reflection() {
        let r = reflect(Vec3::new(1.0, -1.0, 0.0), Vec3::Y);
        assert_eq!(r, Vec3::new(1.0, 1.0, 0.0));
    }
}
