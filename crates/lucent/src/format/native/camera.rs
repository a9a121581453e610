//! The camera and the image settings: the root file's `camera` and `image` win, otherwise the
//! first included file's; the camera's projection keys (aperture, view width, panorama) and the
//! image's backdrop, fog, filter, sampling, integrator and output settings are checked and
//! applied.

use super::animation::Animated;
use super::loader::Loader;
use super::source::Source;
use super::spec::{
    self, BackgroundSpec, EncodingSpec, ExrSpec, FilterKindSpec, FovSpans, IntegratorSpec,
    ProjectionSpec, SceneFile, ToneMapSpec,
};
use super::values::{self, Located, Vector};
use crate::background::{Backdrop, EnvironmentError, EnvironmentMap, Fog, Sky};
use crate::camera::{Camera, Projection};
use crate::format::LoadError;
use crate::image::{Encoding, ExrPrecision, ToneMap};
use crate::sampling::{Adaptive, Filter, FilterKind};
use crate::scene::Scene;
use crate::transport::{IntegratorKind, PathOptions};
use glam::Vec3;
use std::sync::Arc;

/// An error at `key` when it is given but not `allowed`.
fn forbid<T>(
    source: &Source,
    key: &Option<Located<T>>,
    allowed: bool,
    message: &str,
) -> Result<(), LoadError> {
    match key {
        Some(key) if !allowed => Err(source.error_at(key, message.to_string())),
        _ => Ok(()),
    }
}

impl Loader {
    /// A scene with the camera and image settings of `files` (which has at least the root file).
    pub(super) fn scene_with_camera(
        &self,
        files: &[(usize, SceneFile)],
        root: usize,
    ) -> Result<Scene, LoadError> {
        // The root file's camera and image win; otherwise the first included file's.
        let with_camera = files
            .iter()
            .rev()
            .find(|(_, f)| f.camera.is_some())
            .map(|(i, f)| (*i, f));
        let Some((camera_file, camera_spec)) =
            with_camera.and_then(|(i, f)| f.camera.as_ref().map(|c| (i, c)))
        else {
            return Err(LoadError::File {
                path: self.sources[root].path.clone(),
                message: "no camera: a scene needs `camera: { position: [..], look_at: [..] }`"
                    .into(),
            });
        };
        let c = &camera_spec.value;
        let at = |value: &Animated<Vector>| self.at(camera_file, value).map(|v| v.vec3());
        let (position, look_at) = (at(&c.position)?, at(&c.look_at)?);
        let up = self.at(camera_file, &c.up)?.vec3();
        let fov = self.at(camera_file, &c.fov)?.0;
        let camera = match c.fov_spans {
            FovSpans::Edges => Camera::look_at(position, look_at, up, fov),
            FovSpans::PixelCentres => Camera::look_at_nff(position, look_at, up, fov),
        }
        .map_err(|e| {
            self.sources[camera_file].error_at(camera_spec, format!("invalid camera: {e}"))
        })?;
        let camera = self.projection(camera, c, (position, look_at), camera_file, camera_spec)?;
        let image_at = files
            .iter()
            .rev()
            .find_map(|(i, f)| f.image.clone().map(|image| (*i, image)));
        if let Some((file, image)) = &image_at {
            let pixels = image.value.width.0 as u64 * image.value.height.0 as u64;
            if pixels > crate::limits::MAX_PIXELS {
                return Err(self.sources[*file].error_at(
                    image,
                    format!(
                        "{} x {} is too many pixels (at most {})",
                        image.value.width.0,
                        image.value.height.0,
                        crate::limits::MAX_PIXELS
                    ),
                ));
            }
        }
        let (width, height) = image_at
            .as_ref()
            .map_or((512, 512), |(_, i)| (i.value.width.0, i.value.height.0));
        let mut scene = Scene::new(camera, width, height);
        if let Some((file, image)) = &image_at {
            self.image_settings(&mut scene, &image.value, *file)?;
        }
        Ok(scene)
    }

    /// Applies the camera's projection keys (aperture, view width, panorama) to the pinhole.
    pub(super) fn projection(
        &self,
        camera: Camera,
        c: &spec::CameraSpec,
        (position, look_at): (Vec3, Vec3),
        file: usize,
        at: &Located<spec::CameraSpec>,
    ) -> Result<Camera, LoadError> {
        let source = &self.sources[file];
        let distance = (look_at - position).length();
        let perspective = c.projection == ProjectionSpec::Perspective;
        let value =
            |v: &Option<Located<Animated<values::Positive>>>| -> Result<Option<f32>, LoadError> {
                v.as_ref()
                    .map(|v| self.at(file, &v.value).map(|x| x.0))
                    .transpose()
            };
        let aperture = match &c.aperture {
            Some(a) => self.at(file, &a.value)?.0,
            None => 0.0,
        };
        let focus_distance = value(&c.focus_distance)?;
        let view_width = value(&c.view_width)?;
        forbid(
            source,
            &c.aperture,
            perspective,
            "`aperture` needs the perspective projection",
        )?;
        forbid(
            source,
            &c.focus_distance,
            aperture > 0.0,
            "`focus_distance` needs an `aperture` > 0",
        )?;
        forbid(
            source,
            &c.view_width,
            c.projection == ProjectionSpec::Orthographic,
            "`view_width` needs `projection: orthographic`",
        )?;
        let projection = match c.projection {
            ProjectionSpec::Perspective if aperture > 0.0 => Projection::ThinLens {
                aperture_radius: aperture,
                focus_distance: focus_distance.unwrap_or(distance),
            },
            ProjectionSpec::Perspective => return Ok(camera),
            ProjectionSpec::Orthographic => Projection::Orthographic {
                half_width: view_width.map_or(camera.half_width * distance, |w| w * 0.5),
            },
            ProjectionSpec::Panorama => Projection::Panorama,
        };
        camera
            .with_projection(projection)
            .map_err(|e| source.error_at(at, format!("invalid camera: {e}")))
    }

    /// Background, fog, sampling and output settings of the `image` entry.
    pub(super) fn image_settings(
        &self,
        scene: &mut Scene,
        image: &spec::ImageSpec,
        file: usize,
    ) -> Result<(), LoadError> {
        let source = &self.sources[file];
        scene.samples_per_pixel = image.spp.0;
        scene.max_depth = image.max_depth.0;
        scene.integrator = match image.integrator {
            None | Some(IntegratorSpec::Whitted) => IntegratorKind::Whitted,
            Some(IntegratorSpec::Path) => IntegratorKind::Path,
        };
        let defaults = PathOptions::default();
        scene.path = PathOptions {
            clamp: image.clamp.map(|c| c.0),
            rr_depth: image.rr_depth.map_or(defaults.rr_depth, |d| d.0),
            mis: image.mis.unwrap_or(defaults.mis),
        };
        match image.background.as_ref().map(|b| (&b.value, b)) {
            None => {}
            Some((BackgroundSpec::Color(c), _)) => scene.background = c.vec3(),
            Some((BackgroundSpec::Sky(sky), _)) => {
                scene.backdrop = Backdrop::Sky(Sky {
                    zenith: sky.zenith.vec3(),
                    horizon: sky.horizon.vec3(),
                    nadir: sky.nadir.unwrap_or(sky.horizon).vec3(),
                    up: sky.up.vec3().normalize(),
                })
            }
            Some((BackgroundSpec::Environment(e), at)) => {
                let path = source.directory().join(&e.file.value);
                let map = EnvironmentMap::read(&path, e.up.vec3(), e.front.vec3(), e.intensity.0)
                    .map_err(|error| match error {
                    EnvironmentError::Parallel => source.error_at(at, error.to_string()),
                    _ => source.error_at(
                        &e.file,
                        format!("cannot load the environment image: {error}"),
                    ),
                })?;
                scene.backdrop = Backdrop::Environment(Arc::new(map));
            }
        }
        scene.fog = match &image.fog {
            None => Fog::None,
            Some(spec::FogSpec::Exponential { color, distance }) => Fog::Exponential {
                color: color.vec3(),
                distance: distance.0,
            },
            Some(spec::FogSpec::Linear { color, start, end }) => {
                if !(end.value.0 > start.0) {
                    return Err(
                        source.error_at(end, "the fog's `end` must exceed its `start`".into())
                    );
                }
                Fog::Linear {
                    color: color.vec3(),
                    start: start.0,
                    end: end.value.0,
                }
            }
        };
        if let Some(filter) = &image.filter {
            let kind = match filter.kind {
                FilterKindSpec::Box => FilterKind::Box,
                FilterKindSpec::Tent => FilterKind::Tent,
                FilterKindSpec::Gaussian => FilterKind::Gaussian,
                FilterKindSpec::Mitchell => FilterKind::Mitchell,
            };
            let radius = match &filter.radius {
                Some(r) if r.value.0 < 0.5 || r.value.0 > 16.0 => {
                    return Err(source.error_at(
                        r,
                        format!(
                            "the filter radius must be from 0.5 to 16 pixels, found {}",
                            r.value.0
                        ),
                    ))
                }
                Some(r) => r.value.0,
                None => kind.default_radius(),
            };
            scene.sampling.filter = Filter { kind, radius };
        }
        scene.sampling.adaptive = image.adaptive.as_ref().map(|a| Adaptive {
            threshold: a.threshold.0,
            depth: a.depth.0,
        });
        let output = &mut scene.output;
        output.encoding = match (image.encoding, &image.gamma) {
            (Some(_), Some(gamma)) => {
                return Err(
                    source.error_at(gamma, "give either `encoding` or `gamma`, not both".into())
                )
            }
            (_, Some(gamma)) => Encoding::Gamma(gamma.value.0),
            (Some(EncodingSpec::Srgb), None) => Encoding::Srgb,
            (Some(EncodingSpec::Linear) | None, None) => Encoding::Linear,
        };
        output.exposure = image.exposure.map_or(0.0, |e| e.0);
        output.tone_map = match image.tonemap {
            None | Some(ToneMapSpec::Clamp) => ToneMap::Clamp,
            Some(ToneMapSpec::Reinhard) => ToneMap::Reinhard,
            Some(ToneMapSpec::Aces) => ToneMap::Aces,
        };
        output.bit_depth = image.bit_depth.map_or(8, |b| b.0);
        output.exr = match image.exr {
            None | Some(ExrSpec::Float) => ExrPrecision::Float,
            Some(ExrSpec::Half) => ExrPrecision::Half,
        };
        output.alpha = image.alpha;
        Ok(())
    }
}
