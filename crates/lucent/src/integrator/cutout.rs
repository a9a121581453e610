//! Alpha cut-outs in the path tracer: where a surface's alpha coverage is 0 at a hit (glTF's
//! MASK below its cutoff, a BLEND alpha of 0), the surface is not there for any ray. Camera and
//! bounce rays go on past the hole as the same ray (no vertex, no random numbers, the previous
//! vertex's BSDF density kept for the weights of emitters found behind it), and light-sampling
//! shadow rays pass it, so the two strategies see the same scene and multiple importance
//! sampling counts each light once. A partial coverage (BLEND) stays the BSDF's straight-through
//! lobe and blocks shadow rays, as every transmitting BSDF does in the path tracer.
//!
//! Only accel slots that may carry a material with a coverage are looked at again: an any-hit
//! shadow ray that finds another slot is blocked at once, and a scene without coverage pays one
//! branch.

use super::whitted::{Context, Integrator};
use crate::accel::{Accel, Hit};
use crate::geometry::{offset_scale, Ray};
use crate::material::Material;
use crate::scene::Scene;
use crate::shape::Shape;

/// A ray goes on past at most this many holes; the next surface then counts as there.
const MAX_HOLES: u32 = 64;

/// Which accel slots may have holes.
pub(super) struct Cutouts {
    /// For each accel slot: a material it may carry has a coverage (empty: none has).
    slots: Vec<bool>,
}

/// May a shape's parts (instances, CSG leaves) carry a material with a coverage?
fn parts_cut(shape: &Shape, scene: &Scene) -> bool {
    let cut = |m: &Option<u32>| {
        m.is_some_and(|m| {
            scene
                .materials
                .get(m as usize)
                .is_some_and(Material::has_coverage)
        })
    };
    match shape {
        Shape::Group(g) => g.materials.iter().any(cut),
        Shape::Transformed(t) => parts_cut(&t.shape, scene),
        Shape::Clipped(c) => parts_cut(&c.shape, scene),
        Shape::Csg(c) => c.leaves().iter().any(|leaf| cut(&leaf.material)),
        _ => false,
    }
}

impl Cutouts {
    pub(super) fn new(scene: &Scene, accel: &Accel) -> Cutouts {
        if !scene.materials.iter().any(Material::has_coverage) {
            return Cutouts { slots: Vec::new() };
        }
        let slots = accel
            .shapes()
            .iter()
            .enumerate()
            .map(|(slot, shape)| {
                let own = scene
                    .material_of_shape(accel.scene_index(slot))
                    .unwrap_or(0) as usize;
                scene.materials.get(own).is_some_and(Material::has_coverage)
                    || parts_cut(shape, scene)
            })
            .collect();
        Cutouts { slots }
    }

    #[inline]
    fn may_cut(&self, slot: u32) -> bool {
        self.slots.get(slot as usize).copied().unwrap_or(false)
    }

    /// Is the surface at `hit` a hole (coverage 0 there)?
    pub(super) fn is_hole(&self, base: &Integrator, ray: &Ray, hit: &Hit) -> bool {
        if !self.may_cut(hit.primitive) {
            return false;
        }
        let material = base.material_of(hit);
        let Some(coverage) = material.bsdf.as_ref().and_then(|b| b.coverage()) else {
            return false;
        };
        let value = match coverage {
            crate::texture::ScalarSource::Constant(c) => *c,
            texture => {
                let shape = &base.accel.shapes()[hit.primitive as usize];
                let surface = shape.surface_for_shading(ray, &hit.local(), true);
                texture.at(&base.texture_point(hit, &surface, material).0)
            }
        };
        !(value > 0.0)
    }

    /// The closest hit along `ray` that is not a hole (the ray keeps its origin and direction).
    #[inline]
    pub(super) fn closest(
        &self,
        base: &Integrator,
        ray: &Ray,
        context: &mut Context,
    ) -> Option<Hit> {
        let hit = base.accel.intersect(ray, &mut context.stats);
        if self.slots.is_empty() {
            return hit;
        }
        self.past_holes(base, ray, hit, context)
    }

    #[inline(never)]
    fn past_holes(
        &self,
        base: &Integrator,
        ray: &Ray,
        mut hit: Option<Hit>,
        context: &mut Context,
    ) -> Option<Hit> {
        let mut rest = *ray;
        for _ in 0..MAX_HOLES {
            let found = hit?;
            if !self.is_hole(base, &rest, &found) {
                return Some(found);
            }
            rest.t_min = found.t + offset_scale(rest.at(found.t), &rest, found.t);
            hit = base.accel.intersect(&rest, &mut context.stats);
        }
        hit
    }

    /// Does the shadow ray reach its end: nothing on it but holes?
    #[inline]
    pub(super) fn unoccluded(
        &self,
        base: &Integrator,
        shadow: &Ray,
        context: &mut Context,
    ) -> bool {
        match base.accel.occluder(shadow, &mut context.stats) {
            None => true,
            Some(slot) if !self.may_cut(slot) => false,
            Some(_) => self.through_holes(base, shadow, context),
        }
    }

    #[inline(never)]
    fn through_holes(&self, base: &Integrator, shadow: &Ray, context: &mut Context) -> bool {
        let mut rest = *shadow;
        for _ in 0..MAX_HOLES {
            let Some(hit) = base.accel.intersect(&rest, &mut context.stats) else {
                return true;
            };
            if !self.is_hole(base, &rest, &hit) {
                return false;
            }
            rest.t_min = hit.t + offset_scale(rest.at(hit.t), &rest, hit.t);
        }
        false
    }
}
