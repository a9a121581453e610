//! Whitted shading: emission + ambient + Lambert diffuse + Phong or Blinn highlights for each
//! visible light, hard shadows, recursive mirror reflection and refraction (Snell's law; total
//! internal reflection sends the transmitted weight into the reflection ray; optional Fresnel
//! weights; Beer-Lambert absorption of rays arriving from inside a solid). Material values come
//! from [`Material::values_at`] when textured (evaluated in the object's space, with bump-mapped
//! normals), else from its constants.
//!
//! The SPD protocol's rules hold exactly: every ray hitting a reflective or transmitting surface
//! below the depth limit spawns a reflection ray; every ray hitting a transmitting surface spawns a
//! refraction ray unless total internal reflection occurs; no shadow ray is cast toward a light the
//! (viewer-facing) normal turns away from. All surfaces are hit from both sides; normals are
//! turned toward the incoming ray, and a ray is entering a transmitting solid when it meets the
//! outward side.

use crate::accel::{Accel, Hit};
use crate::geometry::{offset_origin, offset_scale, Ray};
use crate::material::{Highlight, Material, SurfaceValues};
use crate::scene::Scene;
use crate::shape::{Shape, Surface};
use crate::stats::RayStats;
use crate::texture::TexturePoint;
use glam::{Mat3A, Vec3};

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
                let material = self.material_of(&hit);
                FirstHit {
                    depth: hit.t,
                    normal: facing,
                    albedo: self.surface_values(&hit, &surface, material).0.color,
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

    /// Where textures of `material` are read at this hit: the point in the object's own space
    /// (the material copy placed on the object carries object_from_world; a shape inside an
    /// instance is first taken into its definition's space), with the map's linear part for
    /// bump gradients.
    fn texture_point(
        &self,
        hit: &Hit,
        surface: &Surface,
        material: &Material,
    ) -> (TexturePoint, Mat3A) {
        let shape = &self.accel.shapes[hit.primitive as usize];
        let mut point = surface.point;
        let mut object_from_world = material.object_from_world.matrix3;
        if let Shape::Transformed(placed) = shape {
            if shape.part_material(hit.part).is_some() {
                point = placed.object_from_world.transform_point3(point);
                object_from_world *= placed.object_from_world.matrix3;
            }
        }
        let at = TexturePoint {
            point: material.object_from_world.transform_point3(point),
            uv: surface.uv,
        };
        (at, object_from_world)
    }

    /// The material's values at a hit, and the shading normal (bump mapped when the material says
    /// so; on the shape's front side like the surface's).
    #[inline]
    fn surface_values(
        &self,
        hit: &Hit,
        surface: &Surface,
        material: &Material,
    ) -> (SurfaceValues, Vec3) {
        let Some(textures) = &material.textures else {
            return (material.constant_values(), surface.shading_normal);
        };
        let (at, object_from_world) = self.texture_point(hit, surface, material);
        let normal = match &textures.bump {
            Some(bump) => bump.perturb(&at, surface.shading_normal, &object_from_world),
            None => surface.shading_normal,
        };
        (material.values_at(&at), normal)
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
        let (values, front_shading) = self.surface_values(hit, surface, material);
        let d = ray.direction;
        let entering = surface.geometric_normal.dot(d) < 0.0;
        let (geometric, shading) = if entering {
            (surface.geometric_normal, front_shading)
        } else {
            (-surface.geometric_normal, -front_shading)
        };
        let point = surface.point;
        let scale = offset_scale(point, ray, hit.t);
        // A one-sided surface seen from behind takes no light from the lights.
        let lit = entering || material.two_sided;
        let diffuse = if lit {
            values.color * values.diffuse
        } else {
            Vec3::ZERO
        };
        let specular = if lit { values.specular } else { 0.0 };
        let mut color = self.scene.ambient * (values.color * values.ambient) + values.emission;
        // The ray reached this point from inside the solid: Beer-Lambert absorption over its length.
        let absorb = |color: Vec3| {
            if entering || material.absorption == Vec3::ZERO {
                color
            } else {
                color * (-material.absorption * hit.t).exp()
            }
        };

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
            if specular > 0.0 {
                contribution += Vec3::splat(
                    specular
                        * highlight(material.highlight, to_light, shading, d, values.shininess),
                );
            }
            color += intensity * contribution;
        }

        if depth >= self.max_depth || !material.spawns_reflection() {
            return absorb(color);
        }
        let mut reflection_weight = values.reflection;
        if values.transmission > 0.0 {
            let eta = if entering {
                1.0 / material.ior
            } else {
                material.ior
            };
            match refract(d, shading, eta) {
                Some(direction) => {
                    // Fresnel: the dielectric reflects F of the transmitted share (0 without).
                    let reflected = material.reflectance(-d.dot(shading), entering);
                    reflection_weight += Vec3::splat(values.transmission * reflected);
                    context.stats.refraction_rays += 1;
                    let origin = offset_origin(point, geometric, direction, scale);
                    let refracted = Ray::new(origin, direction);
                    color += (values.transmission * (1.0 - reflected))
                        * self.trace(&refracted, depth + 1, RayKind::Refraction, context);
                }
                None => reflection_weight += Vec3::splat(values.transmission),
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
        absorb(color + reflection_weight * incoming)
    }
}

/// The highlight of a light in direction `to_light` seen along `d` (toward the surface), before
/// the specular weight: Phong's (R . V)^n or Blinn's (N . H)^n, 0 when facing away.
#[inline]
fn highlight(kind: Highlight, to_light: Vec3, normal: Vec3, d: Vec3, shininess: f32) -> f32 {
    let cosine = match kind {
        Highlight::Phong => reflect(-to_light, normal).dot(-d),
        Highlight::Blinn => (to_light - d).normalize_or_zero().dot(normal),
    };
    if cosine > 0.0 {
        cosine.powf(shininess)
    } else {
        0.0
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

    /// Light and viewer at angle a on either side of the normal: both highlights peak (R = V and
    /// H = N). Light and viewer together at angle a: Phong sees cos 2a, Blinn cos a.
    #[test]
    fn phong_and_blinn_highlights() {
        let a = 0.3f32;
        let n = Vec3::Z;
        let to_light = Vec3::new(a.sin(), 0.0, a.cos());
        let mirrored_view = Vec3::new(-a.sin(), 0.0, a.cos());
        for kind in [Highlight::Phong, Highlight::Blinn] {
            assert!((highlight(kind, to_light, n, -mirrored_view, 10.0) - 1.0).abs() < 1e-5);
        }
        let phong = highlight(Highlight::Phong, to_light, n, -to_light, 1.0);
        let blinn = highlight(Highlight::Blinn, to_light, n, -to_light, 1.0);
        assert!((phong - (2.0 * a).cos()).abs() < 1e-5);
        assert!((blinn - a.cos()).abs() < 1e-5);
        // Behind the surface: none.
        assert_eq!(highlight(Highlight::Blinn, -n, n, -n, 5.0), 0.0);
    }

    #[test]
    fn mirror_reflection() {
        let r = reflect(Vec3::new(1.0, -1.0, 0.0), Vec3::Y);
        assert_eq!(r, Vec3::new(1.0, 1.0, 0.0));
    }
}
