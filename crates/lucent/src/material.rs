//! Materials: the Whitted model. A surface colour lit by ambient, Lambert diffuse and Phong
//! highlights, plus mirror reflection and refraction weights.
//!
//! NFF `f r g b Kd Ks Shine T ior` maps to colour (r g b), `diffuse` Kd, `specular` (highlight
//! weight) Ks with exponent Shine, `reflection` Ks, `transmission` T and `ior`. When Ks + T > 1
//! (it happens in real files) reflection and transmission are scaled by 1 / (Ks + T), so a
//! surface never returns more light than reaches it.

use glam::Vec3;

#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub color: Vec3,
    pub diffuse: f32,
    pub specular: f32,
    pub shininess: f32,
    pub reflection: f32,
    pub transmission: f32,
    pub ior: f32,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            color: Vec3::ONE,
            diffuse: 1.0,
            specular: 0.0,
            shininess: 1.0,
            reflection: 0.0,
            transmission: 0.0,
            ior: 1.0,
        }
    }
}

impl Material {
    /// The NFF fill colour and coefficients.
    pub fn from_nff(color: Vec3, kd: f32, ks: f32, shine: f32, t: f32, ior: f32) -> Material {
        let total = ks + t;
        let scale = if total > 1.0 { 1.0 / total } else { 1.0 };
        Material {
            color,
            diffuse: kd,
            specular: ks,
            shininess: shine,
            reflection: ks * scale,
            transmission: t * scale,
            ior: if ior > 0.0 { ior } else { 1.0 },
        }
    }

    /// Spawns a reflection ray when hit (reflective or transmitting, per the SPD protocol).
    pub fn spawns_reflection(&self) -> bool {
        self.reflection > 0.0 || self.transmission > 0.0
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
        let m = Material::from_nff(Vec3::ONE, 0.1, 0.1, 10.0, 0.9, 0.0);
        assert_eq!((m.reflection, m.transmission, m.ior), (0.1, 0.9, 1.0));
        assert!(m.spawns_reflection());
        assert!(!Material::default().spawns_reflection());
    }
}
