//! Which light-transport algorithm renders a scene: Whitted's recursive ray tracing (the
//! default, the classic and SPD images) or unidirectional path tracing with next-event
//! estimation and multiple importance sampling (`integrator/path.rs`), and the path
//! tracer's options. Scene syntax: `image: { integrator: path, clamp: 20, rr_depth: 5 }`.

/// The integrator a render uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum IntegratorKind {
    #[default]
    Whitted,
    Path,
}

impl std::str::FromStr for IntegratorKind {
    type Err = String;

    /// `whitted` or `path`.
    fn from_str(text: &str) -> Result<IntegratorKind, String> {
        match text {
            "whitted" => Ok(IntegratorKind::Whitted),
            "path" => Ok(IntegratorKind::Path),
            _ => Err(format!(
                "unknown integrator '{text}': expected whitted or path"
            )),
        }
    }
}

impl IntegratorKind {
    pub fn name(self) -> &'static str {
        match self {
            IntegratorKind::Whitted => "whitted",
            IntegratorKind::Path => "path",
        }
    }
}

/// The path tracer's options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathOptions {
    /// Largest value a sample's radiance may have per channel (fireflies), None: unclamped and
    /// unbiased (the default).
    pub clamp: Option<f32>,
    /// Russian roulette starts after this many bounces (Mitsuba's rr_depth, 5).
    pub rr_depth: u32,
    /// Multiple importance sampling between light and BSDF sampling (power heuristic); off
    /// leaves emitters to light sampling where it can reach them (for checking the estimator).
    pub mis: bool,
}

impl Default for PathOptions {
    fn default() -> Self {
        PathOptions {
            clamp: None,
            rr_depth: 5,
            mis: true,
        }
    }
}
