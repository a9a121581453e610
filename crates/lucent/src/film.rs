//! The film: linear RGB pixels, their coverage (alpha) and the optional AOV buffers (what the
//! pixel-centre ray saw first).

use crate::integrator::FirstHit;
use glam::Vec3;

/// Which arbitrary output variables to record.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AovSet {
    pub depth: bool,
    pub normal: bool,
    pub albedo: bool,
    pub id: bool,
}

impl AovSet {
    pub fn any(&self) -> bool {
        self.depth || self.normal || self.albedo || self.id
    }

    /// Parses a comma-separated list such as `depth,normal,albedo,id`.
    pub fn parse(list: &str) -> Result<AovSet, String> {
        let mut set = AovSet::default();
        for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            match name {
                "depth" => set.depth = true,
                "normal" => set.normal = true,
                "albedo" => set.albedo = true,
                "id" => set.id = true,
                other => {
                    return Err(format!(
                        "unknown AOV '{other}': expected depth, normal, albedo or id"
                    ))
                }
            }
        }
        Ok(set)
    }
}

#[derive(Clone, Debug)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<Vec3>,
    /// Filtered fraction of eye samples that hit something, per pixel. When the output has an
    /// alpha channel, `pixels` are premultiplied by it (eye rays that miss add nothing).
    pub alpha: Vec<f32>,
    pub aovs: AovSet,
    pub depth: Vec<f32>,
    pub normal: Vec<Vec3>,
    pub albedo: Vec<Vec3>,
    pub id: Vec<f32>,
}

impl Film {
    pub fn new(width: u32, height: u32, aovs: AovSet) -> Film {
        let n = width as usize * height as usize;
        let sized = |on: bool| if on { n } else { 0 };
        Film {
            width,
            height,
            pixels: vec![Vec3::ZERO; n],
            alpha: vec![0.0; n],
            aovs,
            depth: vec![f32::INFINITY; sized(aovs.depth)],
            normal: vec![Vec3::ZERO; sized(aovs.normal)],
            albedo: vec![Vec3::ZERO; sized(aovs.albedo)],
            id: vec![-1.0; sized(aovs.id)],
        }
    }

    pub fn set_first_hit(&mut self, index: usize, first: &FirstHit) {
        if self.aovs.depth {
            self.depth[index] = first.depth;
        }
        if self.aovs.normal {
            self.normal[index] = first.normal;
        }
        if self.aovs.albedo {
            self.albedo[index] = first.albedo;
        }
        if self.aovs.id {
            self.id[index] = first.id;
        }
    }
}
