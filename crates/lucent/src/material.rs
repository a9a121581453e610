//! Materials: the Whitted model. At a hit the surface returns
//!
//!   emission + ambient light · colour · ambient
//!   + Σ lights · (colour · diffuse · cos θ + specular · highlight^shininess)
//!   + reflection weight · reflection colour · (mirror ray)
//!   + transmission weight · (refracted ray)
//!
//! with a Phong highlight (mirror direction of the light against the view) or a Blinn one (half
//! vector against the normal). With `fresnel`, the transmitted share T is split by the dielectric
//! reflectance F at the hit (exact equations, or Schlick's approximation): T F joins the mirror ray
//! and T (1 - F) refracts, so energy is conserved. Inside a transparent solid, light is absorbed
//! per unit distance (Beer-Lambert): a ray arriving at a surface from inside is attenuated by
//! exp(-absorption · distance). Every colour or number may be a texture ([`crate::texture`]).
//!
//! Two-sided (the default) surfaces are lit on whichever side the viewer sees. A one-sided surface
//! is lit only on its front (the side its geometric normal points to: outside for solids, the
//! counter-clockwise side for polygons and triangles); seen from the back it shows its emission
//! and ambient light only. Rays still hit it, and it still casts shadows.
//!
//! NFF `f r g b Kd Ks Shine T ior` maps to colour (r g b), `diffuse` and `ambient` Kd, `specular`
//! (highlight weight) Ks with exponent Shine, `reflection` Ks, `transmission` T and `ior`. When
//! Ks + T > 1 (it happens in real files) reflection and transmission are scaled by 1 / (Ks + T), so
//! a surface never returns more light than reaches it.
//!
//! Scene syntax: the `materials` mapping and an object's `material` (docs/scene-format.md,
//! "Materials").

use crate::bsdf::whitted::{from_whitted, WhittedKeys};
use crate::bsdf::{Bsdf, BsdfModel};
use crate::texture::{MaterialTextures, TexturePoint};
use glam::{Affine3A, Vec3};
use std::sync::Arc;

/// The shape of the highlight.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Highlight {
    /// (R · V)^n with R the light's mirror direction (the SPD protocol's).
    #[default]
    Phong,
    /// (N · H)^n with H the half vector of light and view: rounder, wider highlights at grazing
    /// angles; an exponent about 4 times Phong's gives a similar size.
    Blinn,
}

/// How the transmitted share splits between reflection and refraction.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Fresnel {
    /// Fixed weights as written (the SPD protocol's).
    #[default]
    None,
    /// The exact dielectric reflectance for unpolarised light.
    Exact,
    /// Schlick's approximation R0 + (1 - R0)(1 - cos)^5.
    Schlick,
}

/// Unpolarised Fresnel reflectance of a dielectric boundary for light arriving at cos_i (>= 0)
/// from a medium of index n_from into one of n_to: the mean of the s and p reflectances, 1 under
/// total internal reflection.
pub fn fresnel_exact(cos_i: f32, n_from: f32, n_to: f32) -> f32 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let eta = n_from / n_to;
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let rs = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let rp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    (0.5 * (rs * rs + rp * rp)).clamp(0.0, 1.0)
}

/// Schlick's approximation, with the cosine on the optically thinner side (the transmitted
/// angle when leaving a denser medium), 1 under total internal reflection.
pub fn fresnel_schlick(cos_i: f32, n_from: f32, n_to: f32) -> f32 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let r0 = ((n_from - n_to) / (n_from + n_to)).powi(2);
    let cos = if n_from <= n_to {
        cos_i
    } else {
        let eta = n_from / n_to;
        let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
        if sin2_t >= 1.0 {
            return 1.0;
        }
        (1.0 - sin2_t).sqrt()
    };
    r0 + (1.0 - r0) * (1.0 - cos).powi(5)
}

#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub color: Vec3,
    /// Weight of ambient light (NFF: the diffuse weight).
    pub ambient: f32,
    pub diffuse: f32,
    pub specular: f32,
    pub shininess: f32,
    pub highlight: Highlight,
    pub reflection: f32,
    /// Tint of the mirror reflection (white for the SPD protocol; a metal's colour).
    pub reflection_color: Vec3,
    pub transmission: f32,
    pub ior: f32,
    pub fresnel: Fresnel,
    /// Beer-Lambert absorption per unit distance inside the solid, per channel.
    pub absorption: Vec3,
    /// Light the surface gives off by itself (in path mode its radiance).
    pub emission: Vec3,
    /// In path mode, emit only on the front side (Mitsuba's area emitters); Whitted emission
    /// and, by default, path-mode emission show on both sides.
    pub one_sided_emission: bool,
    pub two_sided: bool,
    /// The path tracer's BSDF (`bsdf:`); None reads the Whitted keys as one
    /// ([`Material::whitted_bsdf`]).
    pub bsdf: Option<Arc<BsdfModel>>,
    /// Textured parameters; None is the constant fast path.
    pub textures: Option<Arc<MaterialTextures>>,
    /// Object space of the object this copy of the material is placed on, for solid textures.
    pub object_from_world: Affine3A,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            color: Vec3::ONE,
            ambient: 1.0,
            diffuse: 1.0,
            specular: 0.0,
            shininess: 1.0,
            highlight: Highlight::Phong,
            reflection: 0.0,
            reflection_color: Vec3::ONE,
            transmission: 0.0,
            ior: 1.0,
            fresnel: Fresnel::None,
            absorption: Vec3::ZERO,
            emission: Vec3::ZERO,
            one_sided_emission: false,
            two_sided: true,
            bsdf: None,
            textures: None,
            object_from_world: Affine3A::IDENTITY,
        }
    }
}

/// A material's values at one hit (textures evaluated).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceValues {
    pub color: Vec3,
    pub ambient: f32,
    pub diffuse: f32,
    pub specular: f32,
    pub shininess: f32,
    pub reflection: Vec3,
    pub transmission: f32,
    pub emission: Vec3,
}

impl Material {
    /// The NFF fill colour and coefficients.
    pub fn from_nff(color: Vec3, kd: f32, ks: f32, shine: f32, t: f32, ior: f32) -> Material {
        let total = ks + t;
        let scale = if total > 1.0 { 1.0 / total } else { 1.0 };
        Material {
            color,
            ambient: kd,
            diffuse: kd,
            specular: ks,
            shininess: shine,
            reflection: ks * scale,
            transmission: t * scale,
            ior: if ior > 0.0 { ior } else { 1.0 },
            ..Material::default()
        }
    }

    /// Spawns a reflection ray when hit (reflective or transmitting, per the SPD protocol). A
    /// textured reflection or transmission counts as present.
    pub fn spawns_reflection(&self) -> bool {
        self.reflection > 0.0
            || self.transmission > 0.0
            || self
                .textures
                .as_ref()
                .is_some_and(|t| t.reflection.is_some() || t.transmission.is_some())
    }

    /// Lets light through somewhere: a constant transmission, or a textured one (which may be
    /// zero in places; shadow rays then read it at the hit).
    pub fn may_transmit(&self) -> bool {
        self.transmission > 0.0
            || self
                .textures
                .as_ref()
                .is_some_and(|t| t.transmission.is_some())
    }

    pub fn is_textured(&self) -> bool {
        self.textures.is_some()
    }

    /// Has an alpha coverage (its BSDF's opacity: glTF's MASK and BLEND), so the path tracer
    /// may find holes in it.
    pub fn has_coverage(&self) -> bool {
        self.bsdf.as_ref().is_some_and(|b| b.coverage().is_some())
    }

    /// The constant values (what an untextured material has everywhere).
    #[inline]
    pub fn constant_values(&self) -> SurfaceValues {
        SurfaceValues {
            color: self.color,
            ambient: self.ambient,
            diffuse: self.diffuse,
            specular: self.specular,
            shininess: self.shininess,
            reflection: self.reflection_color * self.reflection,
            transmission: self.transmission,
            emission: self.emission,
        }
    }

    /// The values at a point given in object space (textures evaluated there).
    pub fn values_at(&self, at: &TexturePoint) -> SurfaceValues {
        let mut values = self.constant_values();
        let Some(t) = &self.textures else {
            return values;
        };
        if let Some(c) = &t.color {
            values.color = c.at(at);
        }
        if let Some(s) = &t.ambient {
            values.ambient = s.at(at).max(0.0);
        }
        if let Some(s) = &t.diffuse {
            values.diffuse = s.at(at).max(0.0);
        }
        if let Some(s) = &t.specular {
            values.specular = s.at(at).max(0.0);
        }
        if let Some(s) = &t.shininess {
            values.shininess = s.at(at).max(1e-3);
        }
        let reflection = t.reflection.as_ref().map_or(self.reflection, |s| s.at(at));
        let transmission = t
            .transmission
            .as_ref()
            .map_or(self.transmission, |s| s.at(at));
        // The same normalisation the loader applies to constants: never more out than in.
        let (reflection, transmission) = (reflection.max(0.0), transmission.max(0.0));
        let total = reflection + transmission;
        let scale = if total > 1.0 { 1.0 / total } else { 1.0 };
        let tint = t
            .reflection_color
            .as_ref()
            .map_or(self.reflection_color, |c| c.at(at));
        values.reflection = tint * (reflection * scale);
        values.transmission = transmission * scale;
        if let Some(c) = &t.emission {
            values.emission = c.at(at);
        }
        values
    }

    /// The path tracer's BSDF for a material without `bsdf:`: its Whitted keys at a hit read as
    /// a mix of Lambert, glossy, mirror and refraction lobes ([`crate::bsdf::whitted`]).
    pub fn whitted_bsdf(&self, values: &SurfaceValues) -> Bsdf {
        Bsdf::Whitted(from_whitted(&WhittedKeys {
            color: values.color,
            diffuse: values.diffuse,
            specular: values.specular,
            shininess: values.shininess,
            reflection: values.reflection,
            transmission: values.transmission,
            ior: self.ior,
            fresnel: self.fresnel != Fresnel::None,
        }))
    }

    /// The Fresnel reflectance for a ray meeting the surface at cos_i, entering or leaving.
    #[inline]
    pub fn reflectance(&self, cos_i: f32, entering: bool) -> f32 {
        let (from, to) = if entering {
            (1.0, self.ior)
        } else {
            (self.ior, 1.0)
        };
        match self.fresnel {
            Fresnel::None => 0.0,
            Fresnel::Exact => fresnel_exact(cos_i, from, to),
            Fresnel::Schlick => fresnel_schlick(cos_i, from, to),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ks_plus_t_above_one_is_normalised() {
        let m = Material::from_nff(Vec3::ONE, 0.1, 0.6, 10.0, 0.8, 1.5);
        assert!((m.reflection + m.transmission - 1.0).abs() < 1e-6);
        assert!((m.reflection / m.transmission - 0.75).abs() < 1e-6);
        assert_eq!(m.specular, 0.6, "the highlight keeps Ks");
        assert_eq!(m.ambient, 0.1, "NFF's ambient weight is Kd");
        let m = Material::from_nff(Vec3::ONE, 0.1, 0.1, 10.0, 0.9, 0.0);
        assert_eq!((m.reflection, m.transmission, m.ior), (0.1, 0.9, 1.0));
        assert!(m.spawns_reflection());
        assert!(!Material::default().spawns_reflection());
    }

    /// Textbook values: normal incidence ((n - 1) / (n + 1))^2, Brewster's angle.
    #[test]
    fn fresnel_exact_known_values() {
        for n in [1.33f32, 1.5, 2.4] {
            let r0 = ((n - 1.0) / (n + 1.0)).powi(2);
            assert!((fresnel_exact(1.0, 1.0, n) - r0).abs() < 1e-6);
            // Reciprocity at normal incidence: the same from inside.
            assert!((fresnel_exact(1.0, n, 1.0) - r0).abs() < 1e-6);
            // At Brewster's angle tan θ = n the p reflectance is 0, so R = Rs / 2 with
            // Rs = cos²(2θ) for that angle (θ_i + θ_t = 90°: Rs = sin²(θi - θt) = cos²(2θi)).
            let brewster = n.atan();
            let rs = (2.0 * brewster).cos().powi(2);
            let r = fresnel_exact(brewster.cos(), 1.0, n);
            assert!((r - rs / 2.0).abs() < 1e-5, "n = {n}: {r} vs {}", rs / 2.0);
        }
        // Glass at normal incidence: 4%.
        assert!((fresnel_exact(1.0, 1.0, 1.5) - 0.04).abs() < 1e-6);
        // Grazing incidence reflects everything.
        assert!((fresnel_exact(0.0, 1.0, 1.5) - 1.0).abs() < 1e-6);
        // Beyond the critical angle (41.8° for glass) leaving glass: total internal reflection.
        let beyond = 45f32.to_radians().cos();
        assert_eq!(fresnel_exact(beyond, 1.5, 1.0), 1.0);
        assert!(fresnel_exact(43f32.to_radians().cos(), 1.0, 1.5) < 0.1);
        // Equal indices: no boundary.
        assert!(fresnel_exact(0.3, 1.5, 1.5).abs() < 1e-7);
    }

    /// Unpolarised reflectance of n = 1.5 glass in air, worked by hand from Snell's law and the
    /// Fresnel amplitude ratios in their (n1 cos i - n2 cos t) form (a different arrangement from
    /// the code's): 45° gives 5.02%, 60° 8.92%, 80° 38.77%.
    #[test]
    fn fresnel_exact_matches_tabulated_glass() {
        for (degrees, expected) in [(45.0f32, 0.0502), (60.0, 0.0892), (80.0, 0.3877)] {
            let r = fresnel_exact(degrees.to_radians().cos(), 1.0, 1.5);
            assert!((r - expected).abs() < 5e-4, "{degrees}°: {r}");
        }
    }

    #[test]
    fn schlick_agrees_at_the_ends_and_roughly_between() {
        let n = 1.5;
        assert!((fresnel_schlick(1.0, 1.0, n) - 0.04).abs() < 1e-6);
        assert!((fresnel_schlick(0.0, 1.0, n) - 1.0).abs() < 1e-6);
        for degrees in [10.0f32, 30.0, 50.0, 70.0] {
            let c = degrees.to_radians().cos();
            let (s, e) = (fresnel_schlick(c, 1.0, n), fresnel_exact(c, 1.0, n));
            assert!((s - e).abs() < 0.03, "{degrees}°: Schlick {s} vs exact {e}");
        }
        // From inside, past the critical angle.
        assert_eq!(fresnel_schlick(45f32.to_radians().cos(), n, 1.0), 1.0);
    }

    /// Energy: the reflected and transmitted weights of a Fresnel dielectric sum to the
    /// transmitted share, at every angle, both ways.
    #[test]
    fn fresnel_weights_conserve_energy() {
        let m = Material {
            transmission: 1.0,
            ior: 1.5,
            fresnel: Fresnel::Exact,
            ..Material::default()
        };
        for i in 0..=20 {
            let cos = i as f32 / 20.0;
            for entering in [true, false] {
                let f = m.reflectance(cos, entering);
                assert!((0.0..=1.0).contains(&f));
                let (reflected, refracted) = (m.transmission * f, m.transmission * (1.0 - f));
                assert!((reflected + refracted - 1.0).abs() < 1e-6);
            }
        }
        assert_eq!(Material::default().reflectance(0.5, true), 0.0);
    }

    #[test]
    fn textured_weights_are_normalised_like_constants() {
        use crate::texture::ScalarSource;
        let m = Material {
            reflection: 0.6,
            textures: Some(Arc::new(MaterialTextures {
                transmission: Some(ScalarSource::Constant(0.9)),
                ..MaterialTextures::default()
            })),
            ..Material::default()
        };
        let v = m.values_at(&TexturePoint::new(Vec3::ZERO, glam::Vec2::ZERO));
        assert!((v.reflection.x + v.transmission - 1.0).abs() < 1e-6);
        assert!(m.spawns_reflection());
    }
}
