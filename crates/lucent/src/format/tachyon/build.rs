//! Building a lucent scene from what a Tachyon file said: the camera (Tachyon's zoom, aspect ratio
//! and pixel positions mapped onto lucent's camera), lights, shader modes, background and fog, and
//! materials made from Tachyon textures through a cache, so that the millions of identical inline
//! textures a VMD export writes share one material.

use super::{LoadError, Loaded, Location, Warning};
use crate::background::{Backdrop, Fog, Sky};
use crate::camera::{Camera, Projection};
use crate::light::{Light, LightKind, Shadows, Spot};
use crate::material::{Highlight, Material};
use crate::scene::Scene;
use crate::shape::{Shape, SharedVertices, Triangle};
use crate::word_hash::BuildWordHasher;
use glam::Vec3;
use std::collections::HashMap;
use std::path::Path;

use crate::texture::{ColorSource, ColorTexture, MaterialTextures};
use std::sync::Arc;

/// A Tachyon texture as written (`AMBIENT .. DIFFUSE .. SPECULAR .. OPACITY .. [PHONG ..] COLOR`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Texture {
    pub ambient: f32,
    pub diffuse: f32,
    /// Mirror reflection (Tachyon's "specular").
    pub specular: f32,
    pub opacity: f32,
    /// The highlight's weight and exponent (`PHONG PLASTIC|METAL weight PHONG_SIZE exponent`).
    pub phong: f32,
    pub phong_size: f32,
    pub metal: bool,
    pub color: Vec3,
    /// The colour comes from the triangles' vertices (VCSTRI, a vertex array's COLORS).
    pub vertex_colors: bool,
}

impl Texture {
    /// Tachyon's default texture (`reset_tex_table`): white, ambient 0.1, diffuse 0.9.
    pub const DEFAULT: Texture = Texture {
        ambient: 0.1,
        diffuse: 0.9,
        specular: 0.0,
        opacity: 1.0,
        phong: 0.0,
        phong_size: 100.0,
        metal: false,
        color: Vec3::ONE,
        vertex_colors: false,
    };

    /// The bits of every field: equal keys, equal materials.
    fn key(&self) -> [u32; 11] {
        [
            self.ambient.to_bits(),
            self.diffuse.to_bits(),
            self.specular.to_bits(),
            self.opacity.to_bits(),
            self.phong.to_bits(),
            self.phong_size.to_bits(),
            self.metal as u32,
            self.color.x.to_bits(),
            self.color.y.to_bits(),
            self.color.z.to_bits(),
            self.vertex_colors as u32,
        ]
    }

    /// The Whitted material: Tachyon blends a surface's own shading with what lies behind it by
    /// its opacity, so the ambient, diffuse and highlight weights are scaled by the opacity and
    /// the rest passes straight through (index of refraction 1). Tachyon's highlight is Blinn's.
    pub fn material(&self) -> Material {
        let opacity = self.opacity.clamp(0.0, 1.0);
        Material {
            color: self.color,
            ambient: self.ambient * opacity,
            diffuse: self.diffuse * opacity,
            specular: self.phong * opacity,
            shininess: self.phong_size.max(1.0),
            highlight: Highlight::Blinn,
            reflection: self.specular,
            transmission: 1.0 - opacity,
            ior: 1.0,
            textures: self.vertex_colors.then(|| {
                Arc::new(MaterialTextures {
                    color: Some(ColorSource::Texture(Box::new(ColorTexture::VertexColors))),
                    ..MaterialTextures::default()
                })
            }),
            ..Material::default()
        }
    }
}

/// The projection a `CAMERA` block names.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ProjectionKind {
    Perspective,
    Orthographic,
    /// `PERSPECTIVE_DOF FOCALLENGTH f APERTURE a`.
    DepthOfField {
        focal_length: f32,
        aperture: f32,
    },
}

/// A `CAMERA` block as written.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraSpec {
    pub projection: ProjectionKind,
    pub zoom: f32,
    pub aspect_ratio: f32,
    pub antialiasing: u32,
    pub ray_depth: u32,
    pub center: Vec3,
    pub view_direction: Vec3,
    pub up: Vec3,
    pub line: usize,
}

/// Everything read so far, in file order (included files too).
pub(super) struct State {
    pub(super) begun: bool,
    pub(super) ended: bool,
    pub(super) resolution: Option<(u32, u32)>,
    pub(super) camera: Option<CameraSpec>,
    pub(super) shadows: Shadows,
    /// `AMBIENT_OCCLUSION`: the sky colour, the factor on direct light, the sample count.
    pub(super) occlusion: Option<(Vec3, f32, u32)>,
    pub(super) lights: Vec<Light>,
    pub(super) background: Vec3,
    pub(super) backdrop: Backdrop,
    pub(super) fog: Fog,
    pub(super) materials: Vec<Material>,
    /// The key of each material's texture, in the order of `materials`.
    pub(super) keys: Vec<[u32; 11]>,
    cache: HashMap<[u32; 11], u32, BuildWordHasher>,
    /// The last texture's key and material: VMD writes runs of objects in one texture.
    last: Option<([u32; 11], u32)>,
    /// `TEXDEF` and `TEXALIAS` names.
    pub(super) named: Names,
    pub(super) shapes: Vec<Shape>,
    pub(super) shape_material: Vec<u32>,
    /// The vertex normals of the smooth triangles pushed since the chunk began.
    smooth: SharedVertices,
    pub(super) primitives: u32,
    pub(super) warnings: Vec<Warning>,
    /// Where `TRANS_VMD` or `TRANS_RASTER3D` and `FOG_VMD` were given (they matter only with
    /// transparent surfaces and with fog).
    pub(super) transparency_mode: Option<usize>,
    pub(super) fog_vmd: Option<usize>,
    /// Warnings given once per file (a feature ignored everywhere it appears), and where each
    /// stands in `warnings`.
    pub(super) warned: Vec<&'static str>,
    pub(super) warned_at: Vec<usize>,
}

/// The textures named by `TEXDEF` and `TEXALIAS` (compared as written, as Tachyon's hash does).
pub(super) type Names = HashMap<String, Texture>;

impl State {
    pub(super) fn new() -> State {
        State {
            begun: false,
            ended: false,
            resolution: None,
            camera: None,
            shadows: Shadows::Filtered,
            occlusion: None,
            lights: Vec::new(),
            background: Vec3::ZERO,
            backdrop: Backdrop::Uniform,
            fog: Fog::None,
            materials: Vec::new(),
            keys: Vec::new(),
            cache: HashMap::default(),
            last: None,
            named: HashMap::new(),
            shapes: Vec::new(),
            shape_material: Vec::new(),
            smooth: SharedVertices::default(),
            primitives: 0,
            warnings: Vec::new(),
            warned: Vec::new(),
            warned_at: Vec::new(),
            transparency_mode: None,
            fog_vmd: None,
        }
    }

    /// The material of a texture: one per distinct texture.
    #[inline]
    pub(super) fn material(&mut self, texture: &Texture) -> u32 {
        let key = texture.key();
        if let Some((last, index)) = self.last {
            if last == key {
                return index;
            }
        }
        let index = self.material_of(key, || texture.material());
        self.last = Some((key, index));
        index
    }

    /// The material of the texture whose key is `key`, made by `make` if it is new.
    pub(super) fn material_of(&mut self, key: [u32; 11], make: impl FnOnce() -> Material) -> u32 {
        match self.cache.get(&key) {
            Some(&index) => index,
            None => {
                let index = self.materials.len() as u32;
                self.materials.push(make());
                self.keys.push(key);
                self.cache.insert(key, index);
                index
            }
        }
    }

    #[inline]
    pub(super) fn push(&mut self, shape: Shape, material: u32) {
        self.shapes.push(shape);
        self.shape_material.push(material);
        self.primitives += 1;
    }

    /// Pushes a smooth triangle, flat until [`Self::share_normals`] gives it `normals` (and
    /// `colors`).
    pub(super) fn add_smooth(
        &mut self,
        triangle: Triangle,
        normals: [Vec3; 3],
        colors: Option<[Vec3; 3]>,
        material: u32,
    ) {
        let slot = self.shapes.len();
        match colors {
            Some(colors) => self.smooth.add_coloured(slot, normals, colors),
            None => self.smooth.add(slot, normals),
        }
        self.push(Shape::Triangle(triangle), material);
    }

    /// Gives the smooth triangles pushed since the last call their normals.
    pub(super) fn share_normals(&mut self) {
        self.smooth.share(&mut self.shapes);
    }

    pub(super) fn warn(&mut self, path: &Path, line: usize, message: String) {
        self.warnings.push(Warning {
            path: path.to_path_buf(),
            line,
            message,
        });
    }

    /// A warning given only the first time `what` is met.
    pub(super) fn warn_once(&mut self, path: &Path, line: usize, what: &'static str) {
        if !self.warned.contains(&what) {
            self.warned.push(what);
            self.warned_at.push(self.warnings.len());
            self.warn(path, line, what.to_string());
        }
    }
}

/// The lucent camera for a Tachyon one at `width x height` pixels.
///
/// Tachyon's image plane at unit distance spans 1 / zoom vertically and width / height /
/// aspect-ratio times that horizontally; its pixel (i, j) samples the plane at the corner that
/// is half a pixel right of and above the pixel's centre. Its frame is left-handed (right = up x
/// view), lucent's right-handed, so the right vector is reversed. The half-pixel shift is an
/// off-axis window: the forward vector gains the shift (and is then not of unit length), which
/// moves every pinhole ray by exactly that much on the plane.
pub fn camera(spec: &CameraSpec, width: u32, height: u32) -> Result<Camera, String> {
    if !(spec.zoom > 0.0 && spec.zoom.is_finite()) {
        return Err(format!("ZOOM must be positive, found {}", spec.zoom));
    }
    if !(spec.aspect_ratio > 0.0 && spec.aspect_ratio.is_finite()) {
        return Err(format!(
            "ASPECTRATIO must be positive, found {}",
            spec.aspect_ratio
        ));
    }
    let half_height = 0.5 / spec.zoom;
    let half_width = half_height * width as f32 / height as f32 / spec.aspect_ratio;
    let fov = 2.0 * half_width.atan().to_degrees();
    let target = spec.center + spec.view_direction;
    let mut camera =
        Camera::look_at(spec.center, target, spec.up, fov.min(179.9)).map_err(|e| e.to_string())?;
    camera.half_width = half_width;
    camera.right = -camera.right;
    // Half a pixel, on the plane at unit distance (square pixels).
    let half_pixel = half_width / width as f32;
    let shift = camera.right * half_pixel + camera.up * half_pixel;
    match spec.projection {
        ProjectionKind::Perspective => camera.forward += shift,
        ProjectionKind::Orthographic => {
            camera.position += shift;
            camera = camera
                .with_projection(Projection::Orthographic { half_width })
                .map_err(|e| e.to_string())?;
        }
        ProjectionKind::DepthOfField {
            focal_length,
            aperture,
        } => {
            // Tachyon's aperture is an f-number: the lens radius is focal length / (2 f).
            camera.forward += shift;
            camera = camera
                .with_projection(Projection::ThinLens {
                    aperture_radius: focal_length / (2.0 * aperture),
                    focus_distance: focal_length,
                })
                .map_err(|e| format!("PERSPECTIVE_DOF: {e}"))?;
        }
    }
    Ok(camera)
}

/// A point light (`LIGHT`), with `ATTENUATION Kc Kl Kq` where given: lucent has no falloff or
/// inverse-square falloff, so 1 / Kc without the other terms, inverse-square (scaled by 1 / Kq)
/// with only Kq, and otherwise the closest of those with a warning.
pub(super) fn point_light(
    position: Vec3,
    color: Vec3,
    attenuation: Option<[f32; 3]>,
) -> (Light, Option<String>) {
    let (inverse_square, scale, note) = match attenuation {
        None => (false, 1.0, None),
        Some([kc, 0.0, 0.0]) if kc > 0.0 => (false, 1.0 / kc, None),
        Some([0.0, 0.0, kq]) if kq > 0.0 => (true, 1.0 / kq, None),
        Some([kc, kl, kq]) => (
            kq > 0.0,
            1.0 / if kq > 0.0 { kq } else { kc.max(1e-6) },
            Some(format!(
                "light attenuation 1 / ({kc} + {kl} d + {kq} d^2) is approximated by {}",
                if kq > 0.0 {
                    "inverse-square falloff"
                } else {
                    "a constant factor"
                }
            )),
        ),
    };
    let light = Light {
        kind: LightKind::Point {
            position,
            inverse_square,
        },
        color: color * scale,
        shadows: Shadows::Filtered,
    };
    (light, note)
}

/// A `SPOTLIGHT`: full light within `start` degrees of the axis, none beyond `end`.
pub(super) fn spot_light(
    position: Vec3,
    direction: Vec3,
    start: f32,
    end: f32,
    color: Vec3,
) -> Option<Light> {
    let axis = direction.try_normalize()?;
    let outer = end.clamp(0.0, 180.0);
    let inner = start.clamp(0.0, outer);
    Some(Light {
        kind: LightKind::Spot(Spot {
            position,
            axis,
            cos_inner: inner.to_radians().cos(),
            cos_outer: outer.to_radians().cos(),
            inverse_square: false,
        }),
        color,
        shadows: Shadows::Filtered,
    })
}

/// `BACKGROUND_GRADIENT SKY_SPHERE`: Tachyon blends from the bottom to the top colour as the
/// ray's cosine with `up` goes from `bottom_value` to `top_value` (clamped); lucent's sky is
/// linear between its nadir, horizon and zenith colours, taken here from Tachyon's gradient at
/// cosines -1, 0 and 1 (exact when the values are -1 and 1).
pub(super) fn sky(up: Vec3, top_value: f32, bottom_value: f32, top: Vec3, bottom: Vec3) -> Sky {
    let at = |cosine: f32| {
        let span = top_value - bottom_value;
        let t = if span.abs() > 0.0 {
            ((cosine - bottom_value) / span).clamp(0.0, 1.0)
        } else {
            0.5
        };
        bottom.lerp(top, t)
    };
    Sky {
        zenith: at(1.0),
        horizon: at(0.0),
        nadir: at(-1.0),
        up: up.try_normalize().unwrap_or(Vec3::Y),
    }
}

/// The scene from everything read.
pub(super) fn finish(mut state: State, path: &Path) -> Result<Loaded, LoadError> {
    let file_error = |message: &str| LoadError::File {
        path: path.to_path_buf(),
        message: message.to_string(),
    };
    if !state.begun {
        return Err(file_error(
            "no BEGIN_SCENE: expected a Tachyon scene (BEGIN_SCENE, RESOLUTION, CAMERA, objects, END_SCENE)",
        ));
    }
    let (width, height) = state
        .resolution
        .ok_or_else(|| file_error("no RESOLUTION after BEGIN_SCENE"))?;
    if !state.ended {
        let line = state.warnings.last().map_or(1, |w| w.line);
        state.warn(
            path,
            line,
            "no END_SCENE: the scene ends with the file".into(),
        );
    }
    let Some(spec) = state.camera else {
        return Err(file_error(
            "no CAMERA: a Tachyon scene needs a CAMERA block (ZOOM, ASPECTRATIO, ANTIALIASING, RAYDEPTH, CENTER, VIEWDIR, UPDIR)",
        ));
    };
    let camera = camera(&spec, width, height).map_err(|message| LoadError::At {
        location: Location {
            path: path.to_path_buf(),
            line: spec.line,
            column: 1,
            text: String::new(),
        },
        message: format!("invalid CAMERA: {message}"),
    })?;
    if let (Some(line), false) = (state.fog_vmd, state.fog == Fog::None) {
        state.warn(
            path,
            line,
            "FOG_VMD (fog by depth along the view) is rendered as fog by distance from the eye"
                .into(),
        );
    }
    if let Some(line) = state.transparency_mode {
        if state.materials.iter().any(|m| m.transmission > 0.0) {
            state.warn(
                path,
                line,
                "TRANS_VMD and TRANS_RASTER3D transparency modes are rendered as plain opacity"
                    .into(),
            );
        }
    }
    let mut scene = Scene::new(camera, width, height);
    // Tachyon's ambient term is the texture's ambient weight times its colour: white light.
    scene.ambient = Vec3::ONE;
    scene.max_depth = spec.ray_depth.max(1);
    scene.samples_per_pixel = spec.antialiasing + 1;
    scene.background = state.background;
    scene.backdrop = state.backdrop;
    scene.fog = state.fog;
    let shadows = state.shadows;
    let mut lights = state.lights;
    if let Some((color, rescale, samples)) = state.occlusion {
        for light in &mut lights {
            light.color *= rescale;
        }
        lights.push(Light {
            kind: LightKind::AmbientOcclusion {
                strata: ((samples.max(1) as f32).sqrt().round() as u32).max(1),
                max_distance: f32::INFINITY,
            },
            color,
            shadows,
        });
    }
    for light in &mut lights {
        light.shadows = shadows;
    }
    scene.lights = lights;
    if state.materials.is_empty() {
        state.materials.push(Texture::DEFAULT.material());
    }
    scene.materials = state.materials;
    scene.shape_id = (0..state.shapes.len() as u32).collect();
    scene.shapes = state.shapes;
    scene.shape_material = state.shape_material;
    Ok(Loaded {
        scene,
        warnings: state.warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(projection: ProjectionKind, zoom: f32, aspect_ratio: f32) -> CameraSpec {
        CameraSpec {
            projection,
            zoom,
            aspect_ratio,
            antialiasing: 0,
            ray_depth: 4,
            center: Vec3::ZERO,
            view_direction: Vec3::Z,
            up: Vec3::Y,
            line: 1,
        }
    }

    #[test]
    fn camera_samples_where_tachyon_does() {
        // Measured with Tachyon 0.99 (200 x 100, zoom 1): column i samples x = (i + 1 - 100) / 100
        // on the plane z = 1 and row r (from the top) y = (50 - r) / 100; zoom 2 halves both.
        for zoom in [1.0f32, 2.0] {
            let c = camera(&spec(ProjectionKind::Perspective, zoom, 1.0), 200, 100).unwrap();
            for (i, r) in [(0u32, 0u32), (99, 50), (149, 25), (199, 99)] {
                let ray = c.ray(i as f32 + 0.5, r as f32 + 0.5, 200, 100);
                let on_plane = ray.direction / ray.direction.z;
                let x = (i as f32 + 1.0 - 100.0) / 100.0 / zoom;
                let y = (50.0 - r as f32) / 100.0 / zoom;
                assert!((on_plane.x - x).abs() < 1e-6, "{zoom} {i}: {on_plane}");
                assert!((on_plane.y - y).abs() < 1e-6, "{zoom} {r}: {on_plane}");
            }
            let o = camera(&spec(ProjectionKind::Orthographic, zoom, 1.0), 200, 100).unwrap();
            let ray = o.ray(149.5, 25.5, 200, 100);
            assert!((ray.origin.x - 0.5 / zoom).abs() < 1e-6, "{}", ray.origin);
            assert!((ray.origin.y - 0.25 / zoom).abs() < 1e-6, "{}", ray.origin);
            assert_eq!(ray.direction, Vec3::Z);
        }
        // The aspect ratio widens the horizontal span only.
        let c = camera(&spec(ProjectionKind::Perspective, 1.0, 2.0), 200, 100).unwrap();
        assert!((c.half_width - 0.5).abs() < 1e-7);
        assert!(camera(&spec(ProjectionKind::Perspective, 0.0, 1.0), 8, 8).is_err());
    }

    #[test]
    fn identical_textures_share_a_material() {
        let mut state = State::new();
        let red = Texture {
            color: Vec3::X,
            ..Texture::DEFAULT
        };
        let a = state.material(&red);
        let b = state.material(&Texture::DEFAULT);
        assert_eq!(state.material(&red), a);
        assert_ne!(a, b);
        assert_eq!(state.materials.len(), 2);
        let half = Texture {
            opacity: 0.5,
            ..red
        }
        .material();
        assert_eq!(
            (half.ambient, half.diffuse, half.transmission),
            (0.05, 0.45, 0.5)
        );
    }

    #[test]
    fn sky_gradient_at_the_poles_and_horizon() {
        let s = sky(Vec3::Y, 1.0, -1.0, Vec3::ONE, Vec3::ZERO);
        assert_eq!(
            (s.zenith, s.horizon, s.nadir),
            (Vec3::ONE, Vec3::splat(0.5), Vec3::ZERO)
        );
        let s = sky(Vec3::Y, 0.5, -0.5, Vec3::ONE, Vec3::ZERO);
        assert_eq!((s.zenith, s.nadir), (Vec3::ONE, Vec3::ZERO));
    }
}
