//! The options every front end offers over a scene's own settings (the command line's flags, the
//! Python module's keyword arguments, the farm's and the preview's requests), checked and applied
//! in one place: the image size, samples, depth, threads, seed and AOVs become the [`Settings`];
//! the output and sampling options are written into the scene.

use super::settings::{RenderError, Settings};
use crate::film::AovSet;
use crate::image::{Encoding, ExrPrecision, ToneMap};
use crate::sampling::{Adaptive, Filter, FilterKind};
use crate::scene::Scene;
use crate::transport::IntegratorKind;

/// Options over the scene's own settings; `None` (or the default) keeps the scene's.
#[derive(Clone, Debug, Default)]
pub struct Overrides {
    /// Image size; with one side given, the other follows the scene's aspect ratio.
    pub width: Option<u32>,
    pub height: Option<u32>,
    pub spp: Option<u32>,
    pub max_depth: Option<u32>,
    /// Render threads; 0: all cores.
    pub threads: usize,
    pub seed: u64,
    pub aovs: AovSet,
    /// Exposure in stops (finite).
    pub exposure: Option<f32>,
    pub tone_map: Option<ToneMap>,
    pub encoding: Option<Encoding>,
    /// A power-law encoding, value^(1 / gamma); wins over `encoding`.
    pub gamma: Option<f32>,
    /// 8 or 16.
    pub bit_depth: Option<u8>,
    pub exr: Option<ExrPrecision>,
    /// Write an alpha channel (on top of the scene's own request).
    pub alpha: bool,
    /// The reconstruction filter (at its default radius unless `filter_radius` is given).
    pub filter: Option<FilterKind>,
    /// 0.5 to 16 pixels.
    pub filter_radius: Option<f32>,
    /// POV-Ray's adaptive supersampling: the threshold (>= 0; 0.1 when only the depth is given).
    pub adaptive: Option<f32>,
    /// Subdivision levels of adaptive sampling (the scene's, else 3, when only the threshold is
    /// given).
    pub adaptive_depth: Option<u32>,
    /// Whitted or path tracing (the scene's `image: { integrator }` otherwise).
    pub integrator: Option<IntegratorKind>,
    /// The path tracer's firefly clamp (> 0).
    pub clamp: Option<f32>,
}

impl Overrides {
    /// Checks every option, writes the output and sampling ones into `scene` and returns the
    /// render settings (sized by [`Settings::sized`]). Nothing is changed when an option is
    /// refused; the message names the option.
    pub fn apply(&self, scene: &mut Scene) -> Result<Settings, RenderError> {
        let settings = self.settings(scene)?;
        let output = &mut scene.output;
        if let Some(exposure) = self.exposure {
            output.exposure = exposure;
        }
        if let Some(tone_map) = self.tone_map {
            output.tone_map = tone_map;
        }
        match (self.gamma, self.encoding) {
            (Some(gamma), _) => output.encoding = Encoding::Gamma(gamma),
            (None, Some(encoding)) => output.encoding = encoding,
            (None, None) => {}
        }
        if let Some(bits) = self.bit_depth {
            output.bit_depth = bits;
        }
        if let Some(exr) = self.exr {
            output.exr = exr;
        }
        output.alpha |= self.alpha;
        if let Some(kind) = self.integrator {
            scene.integrator = kind;
        }
        if self.clamp.is_some() {
            scene.path.clamp = self.clamp;
        }
        let sampling = &mut scene.sampling;
        if let Some(kind) = self.filter {
            sampling.filter = Filter {
                kind,
                radius: kind.default_radius(),
            };
        }
        if let Some(radius) = self.filter_radius {
            sampling.filter.radius = radius;
        }
        if self.adaptive.is_some() || self.adaptive_depth.is_some() {
            let threshold = self.adaptive.unwrap_or(0.1);
            let depth = self
                .adaptive_depth
                .or(sampling.adaptive.map(|a| a.depth))
                .unwrap_or(3);
            sampling.adaptive = Some(Adaptive { threshold, depth });
        }
        Ok(settings)
    }

    /// Checks every option and returns the render settings (sized by [`Settings::sized`])
    /// without writing anything into the scene: for a scene already prepared (the Python
    /// module's), whose output and sampling options are its own.
    pub fn settings(&self, scene: &Scene) -> Result<Settings, RenderError> {
        let bad = |message: &str| Err(RenderError::Settings(message.to_string()));
        if self.exposure.is_some_and(|e| !e.is_finite()) {
            return bad("exposure must be a finite number");
        }
        if self.gamma.is_some_and(|g| !(g > 0.0 && g.is_finite())) {
            return bad("gamma must be a positive number");
        }
        if self.bit_depth.is_some_and(|b| b != 8 && b != 16) {
            return bad("bit depth must be 8 or 16");
        }
        if self
            .filter_radius
            .is_some_and(|r| !(0.5..=16.0).contains(&r))
        {
            return bad("the filter radius must be from 0.5 to 16 pixels");
        }
        if self.adaptive.is_some_and(|t| !(t >= 0.0 && t.is_finite())) {
            return bad("the adaptive threshold must be a number >= 0");
        }
        if self.clamp.is_some_and(|c| !(c > 0.0 && c.is_finite())) {
            return bad("the clamp must be a positive number");
        }
        let mut settings = Settings::sized(scene, self.width, self.height)?;
        settings.integrator = self.integrator.unwrap_or(settings.integrator);
        if self.clamp.is_some() {
            settings.path.clamp = self.clamp;
        }
        settings.spp = self.spp.unwrap_or(settings.spp);
        settings.max_depth = self.max_depth.unwrap_or(settings.max_depth);
        settings.threads = self.threads;
        settings.seed = self.seed;
        settings.aovs = self.aovs;
        Ok(settings)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Camera;
    use glam::Vec3;

    fn scene(width: u32, height: u32) -> Scene {
        let camera = Camera::look_at(Vec3::new(0.0, -5.0, 0.0), Vec3::ZERO, Vec3::Z, 40.0);
        Scene::new(camera.unwrap(), width, height)
    }

    #[test]
    fn one_side_given_keeps_the_aspect_ratio() {
        let mut s = scene(640, 480);
        let o = Overrides {
            width: Some(320),
            ..Overrides::default()
        };
        let settings = o.apply(&mut s).unwrap();
        assert_eq!((settings.width, settings.height), (320, 240));
        let o = Overrides {
            height: Some(100),
            ..Overrides::default()
        };
        let settings = o.apply(&mut s).unwrap();
        // 100 * 640 / 480 = 133.3, rounded.
        assert_eq!((settings.width, settings.height), (133, 100));
        let none = Overrides::default().apply(&mut s).unwrap();
        assert_eq!(
            (none.width, none.height, none.spp),
            (640, 480, s.samples_per_pixel)
        );
    }

    #[test]
    fn options_are_checked_and_nothing_changes_when_one_is_refused() {
        let mut s = scene(64, 64);
        let before = (s.output, s.sampling);
        for (o, word) in [
            (
                Overrides {
                    exposure: Some(f32::INFINITY),
                    ..Default::default()
                },
                "exposure",
            ),
            (
                Overrides {
                    gamma: Some(0.0),
                    ..Default::default()
                },
                "gamma",
            ),
            (
                Overrides {
                    bit_depth: Some(12),
                    ..Default::default()
                },
                "bit depth",
            ),
            (
                Overrides {
                    filter_radius: Some(0.1),
                    ..Default::default()
                },
                "filter radius",
            ),
            (
                Overrides {
                    adaptive: Some(-1.0),
                    ..Default::default()
                },
                "adaptive",
            ),
            (
                Overrides {
                    width: Some(100_000),
                    height: Some(100_000),
                    ..Default::default()
                },
                "MAX_PIXELS",
            ),
            (
                Overrides {
                    width: Some(0),
                    ..Default::default()
                },
                "at least 1",
            ),
        ] {
            let message = o.apply(&mut s).unwrap_err().to_string();
            assert!(message.contains(word), "{message}");
            assert_eq!((s.output, s.sampling), before);
        }
    }

    #[test]
    fn output_and_sampling_options_reach_the_scene() {
        let mut s = scene(64, 64);
        let o = Overrides {
            exposure: Some(1.5),
            tone_map: Some(ToneMap::Aces),
            encoding: Some(Encoding::Srgb),
            bit_depth: Some(16),
            exr: Some(ExrPrecision::Half),
            alpha: true,
            filter: Some(FilterKind::Mitchell),
            adaptive_depth: Some(2),
            spp: Some(9),
            seed: 7,
            ..Overrides::default()
        };
        let settings = o.apply(&mut s).unwrap();
        assert_eq!((settings.spp, settings.seed), (9, 7));
        assert_eq!(s.output.exposure, 1.5);
        assert_eq!(s.output.tone_map, ToneMap::Aces);
        assert_eq!(s.output.encoding, Encoding::Srgb);
        assert_eq!(
            (s.output.bit_depth, s.output.exr, s.output.alpha),
            (16, ExrPrecision::Half, true)
        );
        assert_eq!(s.sampling.filter.kind, FilterKind::Mitchell);
        assert_eq!(
            s.sampling.filter.radius,
            FilterKind::Mitchell.default_radius()
        );
        assert_eq!(
            s.sampling.adaptive,
            Some(Adaptive {
                threshold: 0.1,
                depth: 2
            })
        );
        // A gamma wins over the named encoding.
        let o = Overrides {
            gamma: Some(2.2),
            encoding: Some(Encoding::Linear),
            ..Default::default()
        };
        o.apply(&mut s).unwrap();
        assert_eq!(s.output.encoding, Encoding::Gamma(2.2));
    }
}
