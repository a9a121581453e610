//! Whitted's integrator: emission + ambient + Lambert diffuse + Phong or Blinn highlights for each
//! visible light sample, shadows (opaque, or filtered through transmitting surfaces; soft from
//! area lights), ambient occlusion, recursive mirror reflection and refraction (Snell's law; total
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
pub use crate::film::FirstHit;
use crate::geometry::{offset_origin, offset_scale, Ray};
use crate::light::{cosine_direction, stratum, Light, LightKind, LightSample, Shadows};
use crate::material::{Highlight, Material, SurfaceValues};
use crate::rng::Rng;
use crate::scene::Scene;
use crate::shape::{Shape, Surface};
use crate::stats::RayStats;
use crate::texture::{uv_derivatives, TexturePoint};
use glam::{Mat3A, Vec3, Vec3A};

/// Per-tile tracing state: the statistics, the shadow cache and the current sample's random
/// stream. The cache holds, for each light and for eye-ray hits versus deeper hits, the (opaque)
/// primitive that last blocked a shadow ray; it is tested first, since neighbouring shadow rays
/// are usually blocked by the same object. Starting empty in every tile keeps the counts
/// independent of scheduling.
pub struct Context {
    pub stats: RayStats,
    shadow_cache: Vec<u32>,
    /// Jitters area-light and ambient-occlusion samples; seeded per (pixel, sample, seed) by
    /// [`Context::begin_sample`], so images do not depend on the thread count. Made on first
    /// use: scenes of point lights never pay for it.
    rng: Option<Rng>,
    /// The (pixel, sample, seed) the stream is seeded from.
    sample: (u64, u32, u64),
}

impl Context {
    /// Starts sample `sample` of pixel `pixel`: the light-sampling stream restarts from it.
    #[inline]
    pub fn begin_sample(&mut self, pixel: u64, sample: u32, seed: u64) {
        self.sample = (pixel, sample, seed);
        self.rng = None;
    }

    /// The current sample's light-sampling stream. Its seed differs from the camera jitter's so
    /// the two are not correlated.
    #[inline]
    pub fn rng(&mut self) -> &mut Rng {
        let (pixel, sample, seed) = self.sample;
        self.rng
            .get_or_insert_with(|| Rng::for_sample(pixel, sample, seed ^ LIGHT_SEED))
    }
}

const NO_OCCLUDER: u32 = u32::MAX;

/// Distinguishes the light-sampling stream from the camera's for the same (pixel, sample, seed).
const LIGHT_SEED: u64 = 0x6C69_6768_7473_2121;

/// A filtered shadow ray gives up (the light is blocked) after crossing this many surfaces.
const MAX_FILTER_SURFACES: u32 = 64;

pub struct Integrator<'a> {
    pub scene: &'a Scene,
    pub accel: &'a Accel,
    max_depth: u32,
    /// Some material transmits, so filtered shadow rays may have to look past a first hit.
    transmitting: bool,
    /// For each accel slot when `transmitting`: nothing in it transmits, so a filtered shadow
    /// ray it blocks is blocked for good (and it may be cached).
    slot_opaque: Vec<bool>,
    /// Point lights without falloff whose shadow rays need only an any-hit test: the SPD light,
    /// shaded by a tight loop of its own.
    point_lights: Vec<PointLight>,
    /// Indices of the other lights in `scene.lights`.
    other_lights: Vec<usize>,
}

/// A point light shaded on the fast path.
struct PointLight {
    /// Its index in `scene.lights` (for the shadow cache).
    index: usize,
    position: Vec3A,
    color: Vec3,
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
        let transmitting = scene.materials.iter().any(Material::may_transmit);
        let slot_opaque = if transmitting {
            let opaque: Vec<bool> = scene.materials.iter().map(|m| !m.may_transmit()).collect();
            accel
                .shapes()
                .iter()
                .enumerate()
                .map(|(slot, shape)| {
                    let own = scene
                        .material_of_shape(accel.scene_index(slot))
                        .unwrap_or(0);
                    opaque[own as usize] && parts_opaque(shape, scene)
                })
                .collect()
        } else {
            Vec::new()
        };
        let mut point_lights = Vec::new();
        let mut other_lights = Vec::new();
        for (index, light) in scene.lights.iter().enumerate() {
            let any_hit = light.shadows == Shadows::Opaque
                || (light.shadows == Shadows::Filtered && !transmitting);
            match light.kind {
                LightKind::Point {
                    position,
                    inverse_square: false,
                } if any_hit => point_lights.push(PointLight {
                    index,
                    position: position.into(),
                    color: light.color,
                }),
                _ => other_lights.push(index),
            }
        }
        Integrator {
            scene,
            accel,
            max_depth,
            transmitting,
            slot_opaque,
            point_lights,
            other_lights,
        }
    }

    /// The material at a hit: the primitive's, or for a shape inside an instance the shape's own
    /// when it has one. The primitive's is the scene's for the slot's shape
    /// ([`Scene::material_of_shape`] of [`Accel::scene_index`]): a copy in slot order would hold
    /// 4 more bytes per primitive through the render (8 MiB of mount10's). Inlined by force:
    /// as a call (the compact indices' match made it one) it cost every shaded hit.
    #[inline(always)]
    pub(super) fn material_of(&self, hit: &Hit) -> &'a Material {
        &self.scene.materials[self.material_index_of(hit)]
    }

    /// The index in `scene.materials` of [`Integrator::material_of`]'s material.
    #[inline(always)]
    pub(super) fn material_index_of(&self, hit: &Hit) -> usize {
        let slot = hit.primitive as usize;
        match self.accel.shapes()[slot].part_material(hit.part) {
            Some(index) => index as usize,
            None => {
                let own = self.scene.material_of_shape(self.accel.scene_index(slot));
                own.unwrap_or(0) as usize
            }
        }
    }

    /// A fresh tracing context (one per tile).
    pub fn context(&self) -> Context {
        Context {
            stats: RayStats::default(),
            shadow_cache: vec![NO_OCCLUDER; 2 * self.scene.lights.len()],
            rng: None,
            sample: (0, 0, 0),
        }
    }

    /// Radiance along an eye ray.
    pub fn eye(&self, ray: &Ray, context: &mut Context) -> Vec3 {
        context.stats.eye_rays += 1;
        self.trace(ray, 1, RayKind::Eye, context)
    }

    /// [`Integrator::eye`] for a ray whose closest hit is already known (found with its
    /// neighbours by [`Integrator::eye_hits`]).
    #[inline]
    pub fn eye_with_hit(&self, ray: &Ray, hit: Option<Hit>, context: &mut Context) -> Vec3 {
        context.stats.eye_rays += 1;
        match hit {
            // Inline: sparse scenes' eye rays mostly miss (tetra's four in five).
            None => self.scene.background_in(ray.direction),
            Some(_) => self.shade_hit(ray, hit, 1, RayKind::Eye, context),
        }
    }

    /// Closest hits of up to eight eye rays (the lanes of `active`: a 4 x 2 block of pixels),
    /// traversed together; their tests count in the context's statistics.
    pub fn eye_hits(
        &self,
        rays: &[Ray; 8],
        active: u32,
        context: &mut Context,
    ) -> [Option<Hit>; 8] {
        self.accel.intersect8(rays, active, &mut context.stats)
    }

    /// What light `light`'s shadow ray lets through: None when blocked, else the filter of the
    /// transmitting surfaces it crosses (exactly one when it crosses none).
    #[inline(always)]
    fn transmittance(
        &self,
        shadow: &Ray,
        shadows: Shadows,
        light: usize,
        depth: u32,
        context: &mut Context,
    ) -> Option<Vec3> {
        if shadows == Shadows::Filtered && self.transmitting {
            return self.filtered_transmittance(shadow, light, depth, context);
        }
        // Opaque shadows (and filtered ones in a scene where nothing transmits): the SPD path.
        if self.shadowed(shadow, light, depth, context) {
            None
        } else {
            Some(Vec3::ONE)
        }
    }

    /// The shadow cache's slot for light `light`: eye-ray hits and deeper hits apart.
    #[inline(always)]
    fn shadow_key(light: usize, depth: u32) -> usize {
        2 * light + (depth > 1) as usize
    }

    /// Does the occluder cached in slot `key` block the shadow ray?
    #[inline(always)]
    fn cached_occluder_blocks(&self, shadow: &Ray, key: usize, context: &mut Context) -> bool {
        let cached = context.shadow_cache[key];
        if cached == NO_OCCLUDER {
            return false;
        }
        context.stats.intersection_tests += 1;
        let blocks = self.accel.shapes()[cached as usize].occluded(shadow);
        context.stats.intersection_hits += blocks as u64;
        blocks
    }

    /// Is the shadow ray toward light `light` blocked by anything? Tries the cached occluder
    /// first. Always inlined: it is on every shadow ray's path.
    #[inline(always)]
    fn shadowed(&self, shadow: &Ray, light: usize, depth: u32, context: &mut Context) -> bool {
        let key = Self::shadow_key(light, depth);
        if self.cached_occluder_blocks(shadow, key, context) {
            return true;
        }
        match self.accel.occluder(shadow, &mut context.stats) {
            Some(slot) => {
                context.shadow_cache[key] = slot;
                true
            }
            None => false,
        }
    }

    /// A filtered shadow ray: the cached (opaque) occluder first, then any hit; only a
    /// transmitting first hit needs the walk along the ray.
    #[inline(never)]
    fn filtered_transmittance(
        &self,
        shadow: &Ray,
        light: usize,
        depth: u32,
        context: &mut Context,
    ) -> Option<Vec3> {
        let key = Self::shadow_key(light, depth);
        if self.cached_occluder_blocks(shadow, key, context) {
            return None;
        }
        match self.accel.occluder(shadow, &mut context.stats) {
            None => Some(Vec3::ONE),
            Some(slot) if self.slot_opaque[slot as usize] => {
                context.shadow_cache[key] = slot;
                None
            }
            Some(_) => self.filter_through(shadow, key, context),
        }
    }

    /// Walks a shadow ray from hit to hit, multiplying colour x transmission of each surface it
    /// crosses (no bending); None at the first opaque one.
    fn filter_through(&self, shadow: &Ray, key: usize, context: &mut Context) -> Option<Vec3> {
        let mut ray = *shadow;
        let mut filter = Vec3::ONE;
        for _ in 0..MAX_FILTER_SURFACES {
            let Some(hit) = self.accel.intersect(&ray, &mut context.stats) else {
                return Some(filter);
            };
            let material = self.material_of(&hit);
            if !material.may_transmit() {
                if self.slot_opaque[hit.primitive as usize] {
                    context.shadow_cache[key] = hit.primitive;
                }
                return None;
            }
            filter *= self.shadow_filter(&ray, &hit, material);
            if filter.max_element() <= 0.0 {
                return None;
            }
            ray.t_min = hit.t + offset_scale(ray.at(hit.t), &ray, hit.t);
        }
        None
    }

    /// What a transmitting surface lets through to a filtered shadow ray: its colour times its
    /// transmission, read from its textures at the hit when it has any.
    #[inline]
    fn shadow_filter(&self, ray: &Ray, hit: &Hit, material: &Material) -> Vec3 {
        if material.textures.is_none() {
            return material.color * material.transmission;
        }
        let surface = self.accel.shapes()[hit.primitive as usize].surface(ray, &hit.local());
        let (at, _) = self.texture_point(hit, &surface, material);
        let values = material.values_at(&at);
        values.color * values.transmission
    }

    /// The shadow ray from `point` toward one light sample: None when blocked, else the filter.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn light_reaches(
        &self,
        point: Vec3,
        geometric: Vec3,
        scale: f32,
        sample: &LightSample,
        light: (usize, &Light),
        depth: u32,
        context: &mut Context,
    ) -> Option<Vec3> {
        let (light_index, light) = light;
        if light.shadows == Shadows::None {
            return Some(Vec3::ONE);
        }
        context.stats.shadow_rays += 1;
        let origin = offset_origin(point, geometric, sample.direction, scale);
        let shadow = Ray::with_range(
            origin,
            sample.direction,
            0.0,
            sample.distance * (1.0 - 1e-5),
        );
        self.transmittance(&shadow, light.shadows, light_index, depth, context)
    }

    /// The sky light reaching `point`, relative to its colour: the mean over cosine-weighted
    /// directions about `shading` of what each lets through within the light's `max_distance`.
    #[allow(clippy::too_many_arguments)]
    fn ambient_occlusion(
        &self,
        point: Vec3,
        geometric: Vec3,
        shading: Vec3,
        scale: f32,
        light: (usize, &Light),
        depth: u32,
        context: &mut Context,
    ) -> Vec3 {
        let (light_index, light) = light;
        let LightKind::AmbientOcclusion {
            strata,
            max_distance,
        } = light.kind
        else {
            return Vec3::ZERO;
        };
        let mut open = Vec3::ZERO;
        for index in 0..strata * strata {
            let (s, t) = stratum(index, strata, context.rng());
            let direction = cosine_direction(shading, s, t);
            if direction.dot(geometric) <= 0.0 {
                continue; // a bent shading normal points it into the surface
            }
            if light.shadows == Shadows::None {
                open += Vec3::ONE;
                continue;
            }
            context.stats.shadow_rays += 1;
            let origin = offset_origin(point, geometric, direction, scale);
            let ray = Ray::with_range(origin, direction, 0.0, max_distance);
            if let Some(filter) =
                self.transmittance(&ray, light.shadows, light_index, depth, context)
            {
                open += filter;
            }
        }
        open / (strata * strata) as f32
    }

    /// The part of light `light` reaching `point` on a surface with unit normal `normal`,
    /// ignoring the cosine: the mean over the light's samples of what their shadow rays let
    /// through (for ambient occlusion, the open fraction of the hemisphere). For tests and tools.
    pub fn light_visibility(
        &self,
        point: Vec3,
        normal: Vec3,
        light: usize,
        context: &mut Context,
    ) -> Vec3 {
        let entry = &self.scene.lights[light];
        let scale = offset_scale(point, &Ray::new(point, normal), 0.0);
        if matches!(entry.kind, LightKind::AmbientOcclusion { .. }) {
            return self.ambient_occlusion(
                point,
                normal,
                normal,
                scale,
                (light, entry),
                1,
                context,
            );
        }
        let count = entry.sample_count();
        let mut total = Vec3::ZERO;
        for index in 0..count {
            if let Some(sample) = entry.sample(point, index, context.rng()) {
                if let Some(filter) =
                    self.light_reaches(point, normal, scale, &sample, (light, entry), 1, context)
                {
                    total += filter;
                }
            }
        }
        total / count as f32
    }

    /// AOV values for the eye ray (not counted in the statistics).
    pub fn first_hit(&self, ray: &Ray) -> FirstHit {
        let mut scratch = RayStats::default();
        match self.accel.intersect(ray, &mut scratch) {
            None => FirstHit::BACKGROUND,
            Some(hit) => {
                let shape = &self.accel.shapes()[hit.primitive as usize];
                let surface = shape.surface(ray, &hit.local());
                let facing = if surface.shading_normal.dot(ray.direction) > 0.0 {
                    -surface.shading_normal
                } else {
                    surface.shading_normal
                };
                let scene_index = self.accel.scene_index(hit.primitive as usize);
                let material = self.material_of(&hit);
                FirstHit {
                    depth: hit.t,
                    normal: facing,
                    albedo: self.surface_values(&hit, &surface, material).0.color,
                    // Empty unless the id AOV is asked for (`render_scene` frees it otherwise).
                    id: self
                        .scene
                        .shape_id
                        .get(scene_index)
                        .map_or(0.0, |&id| id as f32),
                }
            }
        }
    }

    fn trace(&self, ray: &Ray, depth: u32, kind: RayKind, context: &mut Context) -> Vec3 {
        let hit = self.accel.intersect(ray, &mut context.stats);
        self.shade_hit(ray, hit, depth, kind, context)
    }

    /// The radiance along `ray`, whose closest hit is `hit`.
    #[inline(always)]
    fn shade_hit(
        &self,
        ray: &Ray,
        hit: Option<Hit>,
        depth: u32,
        kind: RayKind,
        context: &mut Context,
    ) -> Vec3 {
        let Some(hit) = hit else {
            return self.scene.background_in(ray.direction);
        };
        if kind == RayKind::Eye {
            context.stats.eye_hits += 1;
        }
        // Only textures read the uv.
        let needs_uv = self.material_of(&hit).textures.is_some();
        let surface = self.accel.shapes()[hit.primitive as usize].surface_for_shading(
            ray,
            &hit.local(),
            needs_uv,
        );
        let color = self.shade(ray, &hit, &surface, depth, context);
        // Directions are unit, so t is the distance through the fog.
        self.scene.fog.apply(color, hit.t)
    }

    /// Where textures of `material` are read at this hit: the point in the object's own space
    /// (the material copy placed on the object carries object_from_world; a shape inside an
    /// instance is first taken into its definition's space), with the map's linear part for
    /// bump gradients.
    pub(super) fn texture_point(
        &self,
        hit: &Hit,
        surface: &Surface,
        material: &Material,
    ) -> (TexturePoint, Mat3A) {
        let shape = &self.accel.shapes()[hit.primitive as usize];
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
            color: shape
                .vertex_color(hit.part, hit.u, hit.v)
                .unwrap_or(Vec3::ONE),
            alpha: shape.vertex_alpha(hit.part, hit.u, hit.v).unwrap_or(1.0),
        };
        (at, object_from_world)
    }

    /// The material's values at a hit, and the shading normal (bump mapped when the material says
    /// so; on the shape's front side like the surface's). An untextured material's constants are
    /// inlined at every hit; textures are a call.
    #[inline(always)]
    pub(super) fn surface_values(
        &self,
        hit: &Hit,
        surface: &Surface,
        material: &Material,
    ) -> (SurfaceValues, Vec3) {
        if material.textures.is_none() {
            return (material.constant_values(), surface.shading_normal);
        }
        self.textured_values(hit, surface, material)
    }

    /// [`Self::surface_values`] of a textured material, out of line.
    #[inline(never)]
    fn textured_values(
        &self,
        hit: &Hit,
        surface: &Surface,
        material: &Material,
    ) -> (SurfaceValues, Vec3) {
        let (values, normal, _) = self.surface_values_at(hit, surface, material);
        (values, normal)
    }

    /// [`Self::surface_values`] and the texture point it read the textures at (None without
    /// textures), for the path tracer's textured BSDF at the same hit.
    #[inline]
    pub(super) fn surface_values_at(
        &self,
        hit: &Hit,
        surface: &Surface,
        material: &Material,
    ) -> (SurfaceValues, Vec3, Option<TexturePoint>) {
        let Some(textures) = &material.textures else {
            return (material.constant_values(), surface.shading_normal, None);
        };
        let (at, object_from_world) = self.texture_point(hit, surface, material);
        let normal = match &textures.bump {
            Some(bump) => {
                let frame = if bump.uses_uv() {
                    uv_frame(&self.accel.shapes()[hit.primitive as usize], hit.part)
                } else {
                    None
                };
                bump.perturb(&at, surface.shading_normal, &object_from_world, frame)
            }
            None => surface.shading_normal,
        };
        let normal = match &textures.normal_map {
            Some(map) => {
                let shape = &self.accel.shapes()[hit.primitive as usize];
                let tangent = shape.vertex_tangent(hit.part, hit.u, hit.v);
                let frame = tangent
                    .is_none()
                    .then(|| uv_frame(shape, hit.part))
                    .flatten();
                map.perturb(surface.uv, normal, tangent, frame)
            }
            None => normal,
        };
        (material.values_at(&at), normal, Some(at))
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

        // Diffuse and highlight from unit direction `to_light` at `cosine` = N.L > 0.
        let reflected_light = |to_light: Vec3, cosine: f32| {
            let mut contribution = diffuse * cosine;
            if specular > 0.0 {
                contribution += Vec3::splat(
                    specular
                        * highlight(material.highlight, to_light, shading, d, values.shininess),
                );
            }
            contribution
        };
        // The classic point lights (the SPD's), the hot path: one any-hit shadow ray each.
        // In SIMD lanes, each with the scalar operations in their order: the same values.
        let (point_lanes, shading_lanes) = (Vec3A::from(point), Vec3A::from(shading));
        for light in &self.point_lights {
            let to = light.position - point_lanes;
            let distance = to.length();
            if !(distance > 0.0) {
                continue;
            }
            let to_light = to / distance;
            let cosine = shading_lanes.dot(to_light);
            if cosine <= 0.0 {
                continue; // the normal faces away: no shadow ray (protocol rule 10)
            }
            let to_light = Vec3::from(to_light);
            context.stats.shadow_rays += 1;
            let origin = offset_origin(point, geometric, to_light, scale);
            let shadow = Ray::with_range(origin, to_light, 0.0, distance * (1.0 - 1e-5));
            if self.shadowed(&shadow, light.index, depth, context) {
                continue;
            }
            color += light.color * reflected_light(to_light, cosine);
        }
        // Every other light: falloff, cones, area-light samples, filtered shadows, sky light.
        for &light_index in &self.other_lights {
            let light = &self.scene.lights[light_index];
            if let LightKind::AmbientOcclusion { .. } = light.kind {
                let open = self.ambient_occlusion(
                    point,
                    geometric,
                    shading,
                    scale,
                    (light_index, light),
                    depth,
                    context,
                );
                color += light.color * open * diffuse;
                continue;
            }
            for index in 0..light.sample_count() {
                let Some(sample) = light.sample(point, index, context.rng()) else {
                    continue;
                };
                let cosine = shading.dot(sample.direction);
                if cosine <= 0.0 {
                    continue; // as above: no shadow ray
                }
                let Some(filter) = self.light_reaches(
                    point,
                    geometric,
                    scale,
                    &sample,
                    (light_index, light),
                    depth,
                    context,
                ) else {
                    continue;
                };
                color += sample.intensity * filter * reflected_light(sample.direction, cosine);
            }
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

/// World-space dP/du and dP/dv of the mesh triangle hit (part `part` of an instance), where it
/// has texture coordinates.
fn uv_frame(shape: &Shape, part: u32) -> Option<[Vec3; 2]> {
    match shape {
        Shape::Triangle(triangle) => uv_derivatives(triangle.vertices(), triangle.uvs()?),
        Shape::Group(group) => match group.accel.shapes().get(part as usize)? {
            Shape::Triangle(triangle) => uv_derivatives(triangle.vertices(), triangle.uvs()?),
            _ => None,
        },
        Shape::Transformed(placed) => uv_frame(&placed.shape, part).map(|frame| {
            frame.map(|derivative| placed.world_from_object.transform_vector3(derivative))
        }),
        _ => None,
    }
}

/// Do the materials a compound shape's parts carry (instances, CSG leaves) all block light?
fn parts_opaque(shape: &Shape, scene: &Scene) -> bool {
    let opaque = |m: &Option<u32>| {
        m.is_none_or(|m| {
            scene
                .materials
                .get(m as usize)
                .is_none_or(|m| !m.may_transmit())
        })
    };
    match shape {
        Shape::Group(g) => g.materials.iter().all(opaque),
        Shape::Transformed(t) => parts_opaque(&t.shape, scene),
        Shape::Clipped(c) => parts_opaque(&c.shape, scene),
        Shape::Csg(c) => c.leaves().iter().all(|leaf| opaque(&leaf.material)),
        _ => true,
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

    /// A uv height map on a mesh tilts the normal along the mesh's uv directions: a ramp h = u on
    /// a 2 x 2 quad whose u runs along +y is the surface z = amount y / 2, with normal
    /// (0, -amount / 2, 1); turned 90 degrees about z, (amount / 2, 0, 1).
    #[test]
    fn uv_height_map_on_a_mesh_follows_its_uvs() {
        let dir = std::env::temp_dir().join(format!("lucent-uv-bump-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // 64 pixels from 0 to 252 in steps of 4: between pixel centres h rises 4/255 per 1/64 of u.
        let ramp = image::GrayImage::from_fn(64, 1, |x, _| image::Luma([(4 * x) as u8]));
        ramp.save(dir.join("ramp.png")).unwrap();
        let slope = 4.0 / 255.0 * 64.0;
        let amount = 0.4f32;
        for (rotation, expected) in [
            (0.0f32, Vec3::new(0.0, -amount * slope / 2.0, 1.0)),
            (90.0, Vec3::new(amount * slope / 2.0, 0.0, 1.0)),
        ] {
            let text = format!(
                "camera: {{ position: [0, 0, 5], look_at: [0, 0, 0], up: [0, 1, 0] }}\n\
                 materials:\n  bumpy: {{ bump: {{ image: {{ file: ramp.png, encoding: linear, wrap: clamp }}, amount: {amount} }} }}\n\
                 objects:\n  - mesh: {{ vertices: [[1, -1, 0], [1, 1, 0], [-1, 1, 0], [-1, -1, 0]], \
                 triangles: [[0, 1, 2], [0, 2, 3]], uvs: [[0, 0], [1, 0], [1, 1], [0, 1]] }}\n    \
                 material: bumpy\n    transform: [{{ rotate: [0, 0, {rotation}] }}]\n"
            );
            let scene = crate::format::native::load_text(&text, &dir.join("bump.yaml"))
                .unwrap()
                .scene;
            let accel = Accel::build(&scene.shapes);
            let integrator = Integrator::new(&scene, &accel, 5);
            // Away from the diagonal and the uv edges, where the differences are one-sided.
            let ray = Ray::new(Vec3::new(0.3, -0.2, 3.0), -Vec3::Z);
            let hit = accel.intersect(&ray, &mut RayStats::default()).unwrap();
            let surface = accel.shapes()[hit.primitive as usize].surface(&ray, &hit.local());
            let material = integrator.material_of(&hit);
            let (_, normal) = integrator.surface_values(&hit, &surface, material);
            let expected = expected.normalize();
            assert!(
                (normal - expected).length() < 2e-3,
                "rotated {rotation}: {normal} vs {expected}"
            );
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
