//! Textures: material values that vary over a surface. A texture is a [`Pattern`] (a number in
//! [0, 1] at each point: checker, marble, an image's luminance, ...) placed by a transform and
//! turned into the value a material needs:
//! - a colour, through a colour map (sorted stops, linearly interpolated), a pair of colours or
//!   textures the pattern blends between (which nests textures: a checker of marble and wood),
//!   an image's own colours, or layers painted over each other with an opacity;
//! - a number, mapped linearly from [0, 1] to a range.
//!
//! Bump maps ([`Bump`]) perturb the shading normal by the gradient of a height pattern.
//!
//! Textures are built once by the loader (boxed trees, closed enums dispatched with `match`);
//! evaluating one allocates nothing. Untextured materials never reach this module.
//!
//! Scene syntax: a texture is a mapping with one pattern key where a material takes a colour or a
//! number, e.g. `color: {checker: {}, colors: [[1, 1, 1], [0.1, 0.1, 0.1]]}` (see
//! docs/scene-format.md, "Textures").

pub mod image;
pub mod mean;
pub mod noise;
pub mod pattern;

pub use pattern::{Pattern, PlacedPattern, Projection, TexturePoint};

use self::image::{TextureImage, Wrap};
use glam::{Affine3A, Mat3A, Vec3};
use std::sync::Arc;

/// Colour stops sorted by position, interpolated linearly; below the first stop the first colour,
/// above the last the last.
#[derive(Clone, Debug, PartialEq)]
pub struct ColorMap {
    stops: Vec<(f32, Vec3)>,
}

impl ColorMap {
    /// None when there are no stops. Stops are sorted here (a stable sort: equal positions keep
    /// their order, giving a sharp step).
    pub fn new(mut stops: Vec<(f32, Vec3)>) -> Option<ColorMap> {
        if stops.is_empty() {
            return None;
        }
        stops.sort_by(|a, b| a.0.total_cmp(&b.0));
        Some(ColorMap { stops })
    }

    #[inline]
    pub fn at(&self, value: f32) -> Vec3 {
        let stops = &self.stops;
        let first = stops[0];
        if !(value > first.0) {
            return first.1;
        }
        for pair in stops.windows(2) {
            let ((a, ca), (b, cb)) = (pair[0], pair[1]);
            if value <= b {
                if b > a {
                    return ca.lerp(cb, (value - a) / (b - a));
                }
                return cb;
            }
        }
        stops[stops.len() - 1].1
    }
}

/// A colour: constant (the fast path) or a texture.
#[derive(Clone, Debug, PartialEq)]
pub enum ColorSource {
    Constant(Vec3),
    Texture(Box<ColorTexture>),
}

impl ColorSource {
    #[inline]
    pub fn at(&self, at: &TexturePoint) -> Vec3 {
        match self {
            ColorSource::Constant(c) => *c,
            ColorSource::Texture(t) => t.at(at),
        }
    }
}

/// A number: constant or a pattern mapped to [low, high].
#[derive(Clone, Debug, PartialEq)]
pub enum ScalarSource {
    Constant(f32),
    Texture(Box<ScalarTexture>),
}

impl ScalarSource {
    #[inline]
    pub fn at(&self, at: &TexturePoint) -> f32 {
        match self {
            ScalarSource::Constant(v) => *v,
            ScalarSource::Texture(t) => t.at(at),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct ScalarTexture {
    pub pattern: PlacedPattern,
    pub low: f32,
    pub high: f32,
}

impl ScalarTexture {
    #[inline]
    pub fn at(&self, at: &TexturePoint) -> f32 {
        let v = self.pattern.value(at);
        self.low + (self.high - self.low) * v
    }
}

/// A colour texture.
#[derive(Clone, Debug, PartialEq)]
pub enum ColorTexture {
    /// The pattern's value through a colour map.
    Mapped {
        pattern: PlacedPattern,
        map: ColorMap,
    },
    /// The pattern blends from the first colour (at 0) to the second (at 1); each may itself be a
    /// texture, evaluated at the same point.
    Pair {
        pattern: PlacedPattern,
        first: ColorSource,
        second: ColorSource,
    },
    /// An image's colours at the projected (u, v).
    Image {
        image: Arc<TextureImage>,
        projection: Projection,
        wrap: Wrap,
        pattern_from_object: Affine3A,
    },
    /// Each layer painted over those before it with its opacity (0 leaves what is below).
    Layers(Vec<(ColorSource, ScalarSource)>),
    /// The surface's interpolated per-vertex colour (white where it has none).
    VertexColors,
    /// The two colours multiplied channel by channel (glTF's base colour factor × texture ×
    /// COLOR_0).
    Product(ColorSource, ColorSource),
}

impl ColorTexture {
    #[inline]
    pub fn at(&self, at: &TexturePoint) -> Vec3 {
        match self {
            ColorTexture::Mapped { pattern, map } => map.at(pattern.value(at)),
            ColorTexture::Pair {
                pattern,
                first,
                second,
            } => {
                let v = pattern.value(at);
                // A checker's 0 or 1 needs only one side evaluated.
                if v <= 0.0 {
                    first.at(at)
                } else if v >= 1.0 {
                    second.at(at)
                } else {
                    first.at(at).lerp(second.at(at), v)
                }
            }
            ColorTexture::Image {
                image,
                projection,
                wrap,
                pattern_from_object,
            } => {
                let uv = match projection {
                    Projection::Uv => {
                        let t =
                            pattern_from_object.transform_point3(Vec3::new(at.uv.x, at.uv.y, 0.0));
                        glam::Vec2::new(t.x, t.y)
                    }
                    p => p.uv(pattern_from_object.transform_point3(at.point)),
                };
                image.sample(uv, *wrap)
            }
            ColorTexture::VertexColors => at.color,
            ColorTexture::Product(a, b) => a.at(at) * b.at(at),
            ColorTexture::Layers(layers) => {
                let mut color = Vec3::ZERO;
                for (layer, opacity) in layers {
                    let alpha = opacity.at(at).clamp(0.0, 1.0);
                    if alpha > 0.0 {
                        color = color.lerp(layer.at(at), alpha);
                    }
                }
                color
            }
        }
    }
}

/// What a bump map's height is.
#[derive(Clone, Debug, PartialEq)]
pub enum BumpKind {
    /// Perlin noise: a lumpy surface.
    Bumps { offset: Vec3 },
    /// Noise cubed: mostly flat with sharp pits and bumps (hammered metal).
    Dents { offset: Vec3 },
    /// Turbulence (octaves of |noise|): crumpled, creased.
    Wrinkles { offset: Vec3 },
    /// Concentric waves about the origin of pattern space, wavelength 1, weakening with distance.
    Waves,
    /// Ripples from ten sources scattered in the unit cube (wavelength 1), like rain on a pond.
    Ripples { seed: u32 },
    /// An image's luminance (height map) at the projected (u, v).
    Image(Pattern),
}

/// A perturbation of the shading normal by the gradient of a height field h in pattern space:
/// n' = normalize(n - amount (g - (g . n) n)), g the gradient mapped to world space.
#[derive(Clone, Debug, PartialEq)]
pub struct Bump {
    pub kind: BumpKind,
    pub pattern_from_object: Affine3A,
    pub amount: f32,
}

/// Step of the central differences that take the height's gradient, in pattern space (patterns
/// vary over about one unit; a thousandth resolves them without rounding noise in f32).
const GRADIENT_STEP: f32 = 1e-3;

impl Bump {
    /// A height map read at the surface's (u, v): its slope needs the surface's uv directions.
    pub fn uses_uv(&self) -> bool {
        matches!(&self.kind, BumpKind::Image(p) if p.uses_uv())
    }

    /// The height at a point of pattern space.
    #[inline]
    fn height(&self, q: Vec3, uv: glam::Vec2) -> f32 {
        match &self.kind {
            BumpKind::Bumps { offset } => noise::noise3(q + *offset),
            BumpKind::Dents { offset } => noise::noise3(q + *offset).powi(3),
            BumpKind::Wrinkles { offset } => noise::turbulence(q + *offset, 8, 2.0, 0.5),
            BumpKind::Waves => {
                let r = q.length();
                (std::f32::consts::TAU * r).cos() / (1.0 + r)
            }
            BumpKind::Ripples { seed } => {
                let mut sum = 0.0;
                for i in 0..10 {
                    let source = pattern::hash3(i, 17, 3, *seed);
                    sum += (std::f32::consts::TAU * q.distance(source)).sin();
                }
                sum / 10.0
            }
            BumpKind::Image(pattern) => pattern.value(q, uv),
        }
    }

    /// The perturbed unit normal at `at` (object space point) for world normal `normal`, where
    /// `object_from_world` maps world to object space. `uv_frame` is the surface's world-space
    /// (dP/du, dP/dv) where it has one (meshes with texture coordinates): a uv height map is then
    /// laid along the true uv directions, else along a frame built from the normal.
    pub fn perturb(
        &self,
        at: &TexturePoint,
        normal: Vec3,
        object_from_world: &Mat3A,
        uv_frame: Option<[Vec3; 2]>,
    ) -> Vec3 {
        let q = self.pattern_from_object.transform_point3(at.point);
        let h = GRADIENT_STEP;
        if let BumpKind::Image(p) = &self.kind {
            if p.uses_uv() {
                // Differences in the surface's own (u, v), so a transformed map steepens as it
                // shrinks, as solid bumps do.
                let height_at = |offset: glam::Vec2| {
                    let uv = at.uv + offset;
                    let t = self
                        .pattern_from_object
                        .transform_point3(Vec3::new(uv.x, uv.y, 0.0));
                    self.height(q, glam::Vec2::new(t.x, t.y))
                };
                let du = (height_at(glam::Vec2::new(h, 0.0)) - height_at(glam::Vec2::new(-h, 0.0)))
                    / (2.0 * h);
                let dv = (height_at(glam::Vec2::new(0.0, h)) - height_at(glam::Vec2::new(0.0, -h)))
                    / (2.0 * h);
                return match uv_frame {
                    Some(frame) => uv_frame_perturb(normal, frame, du, dv, self.amount),
                    None => uv_perturb(normal, Vec3::new(du, dv, 0.0), self.amount),
                };
            }
        }
        let uv = at.uv;
        let gradient_pattern = Vec3::new(
            self.height(q + Vec3::X * h, uv) - self.height(q - Vec3::X * h, uv),
            self.height(q + Vec3::Y * h, uv) - self.height(q - Vec3::Y * h, uv),
            self.height(q + Vec3::Z * h, uv) - self.height(q - Vec3::Z * h, uv),
        ) / (2.0 * h);
        // Gradients are covectors: they map back by the transpose of the forward maps.
        let gradient_object = self.pattern_from_object.matrix3.transpose() * gradient_pattern;
        let gradient_world = object_from_world.transpose() * gradient_object;
        let tangential = gradient_world - normal * gradient_world.dot(normal);
        (normal - self.amount * tangential).normalize_or(normal)
    }
}

/// A uv-space gradient (du, dv) applied in a tangent frame built from the normal (for shapes
/// without dP/du, u runs along the normal's projection of the world x axis, or y when the
/// normal is along x).
fn uv_perturb(normal: Vec3, gradient_uv: Vec3, amount: f32) -> Vec3 {
    let reference = if normal.x.abs() < 0.9 {
        Vec3::X
    } else {
        Vec3::Y
    };
    let tangent = (reference - normal * reference.dot(normal)).normalize_or(Vec3::X);
    let bitangent = normal.cross(tangent);
    let tangential = tangent * gradient_uv.x + bitangent * gradient_uv.y;
    (normal - amount * tangential).normalize_or(normal)
}

/// Blinn's bump mapping with the surface's own derivatives: displacing P by amount h n gives
/// the normal dP'/du x dP'/dv = N + amount (h_u (n x dP/dv) + h_v (dP/du x n)), N = dP/du x dP/dv
/// (taken on `normal`'s side).
fn uv_frame_perturb(normal: Vec3, [dpdu, dpdv]: [Vec3; 2], du: f32, dv: f32, amount: f32) -> Vec3 {
    let cross = dpdu.cross(dpdv);
    let length = cross.length();
    if !(length > 0.0) || !length.is_finite() {
        return uv_perturb(normal, Vec3::new(du, dv, 0.0), amount);
    }
    let side = if cross.dot(normal) < 0.0 { -1.0 } else { 1.0 };
    let offset = du * normal.cross(dpdv) + dv * dpdu.cross(normal);
    (normal + (side * amount / length) * offset).normalize_or(normal)
}

/// A tangent-space normal map (glTF's `normalTexture`): each texel's linear RGB in [0, 1] is
/// a unit vector 2 rgb − 1 in the frame (tangent, bitangent, normal) = (dP/du, dP/dv, n) of
/// the surface, green along increasing v (lucent's v runs up the image, so this is glTF's and
/// OpenGL's "+Y up"). The shading normal becomes normalize(x s t + y s b + z n), s the scale.
#[derive(Clone, Debug, PartialEq)]
pub struct NormalMap {
    pub image: Arc<TextureImage>,
    pub wrap: Wrap,
    /// Maps the surface's (u, v, 0) to the image's (a texture transform).
    pub uv_transform: Affine3A,
    /// Multiplies the map's x and y (glTF's `normalTexture.scale`).
    pub scale: f32,
}

impl NormalMap {
    /// The mapped unit normal at texture coordinates `uv` for the front shading normal
    /// `normal`. The frame's tangent is `tangent` (xyz, w = ±1 the bitangent's side of n × t,
    /// from the mesh) where the surface has one, else dP/du of `uv_frame` (the bitangent on
    /// dP/dv's side), else a direction built from the normal; it is made perpendicular to the
    /// normal first. A texture transform's rotation and scale turn the frame with the image.
    pub fn perturb(
        &self,
        uv: glam::Vec2,
        normal: Vec3,
        tangent: Option<glam::Vec4>,
        uv_frame: Option<[Vec3; 2]>,
    ) -> Vec3 {
        let perpendicular = |t: Vec3| (t - normal * normal.dot(t)).try_normalize();
        let from_tangent = tangent.and_then(|t| {
            let along = perpendicular(t.truncate())?;
            Some((along, t.w * normal.cross(along)))
        });
        let from_uvs = || {
            let [dpdu, dpdv] = uv_frame?;
            let along = perpendicular(dpdu)?;
            let across = normal.cross(along);
            Some((
                along,
                if across.dot(dpdv) < 0.0 {
                    -across
                } else {
                    across
                },
            ))
        };
        let (t, b) = from_tangent.or_else(from_uvs).unwrap_or_else(|| {
            let reference = if normal.x.abs() < 0.9 {
                Vec3::X
            } else {
                Vec3::Y
            };
            let along = perpendicular(reference).unwrap_or(Vec3::X);
            (along, normal.cross(along))
        });
        let mapped = self
            .uv_transform
            .transform_point3(Vec3::new(uv.x, uv.y, 0.0));
        let texel = self
            .image
            .sample(glam::Vec2::new(mapped.x, mapped.y), self.wrap);
        let m = (2.0 * texel - Vec3::ONE) * Vec3::new(self.scale, self.scale, 1.0);
        // The image's u and v axes in the surface's (u, v): the inverse of the transform's
        // linear part (identity without a transform).
        let (du, dv) = image_axes(&self.uv_transform);
        let (t, b) = (
            (t * du.x + b * du.y).normalize_or(t),
            (t * dv.x + b * dv.y).normalize_or(b),
        );
        (t * m.x + b * m.y + normal * m.z).normalize_or(normal)
    }
}

/// The directions, in (u, v), along which a uv transform's image u and image v increase: the
/// columns of the inverse of its 2 × 2 linear part (the axes themselves when singular).
fn image_axes(transform: &Affine3A) -> (glam::Vec2, glam::Vec2) {
    let [a, b] = [transform.matrix3.x_axis, transform.matrix3.y_axis];
    let determinant = a.x * b.y - b.x * a.y;
    if !(determinant.abs() > 1e-12) {
        return (glam::Vec2::X, glam::Vec2::Y);
    }
    // inverse of [[a.x, b.x], [a.y, b.y]] is [[b.y, -b.x], [-a.y, a.x]] / det.
    (
        glam::Vec2::new(b.y, -a.y) / determinant,
        glam::Vec2::new(-b.x, a.x) / determinant,
    )
}

/// dP/du and dP/dv of the triangle with corners `positions` and texture coordinates `uvs`;
/// None when the uvs are degenerate (collinear).
pub fn uv_derivatives(positions: [Vec3; 3], uvs: [glam::Vec2; 3]) -> Option<[Vec3; 2]> {
    let (e1, e2) = (positions[1] - positions[0], positions[2] - positions[0]);
    let (d1, d2) = (uvs[1] - uvs[0], uvs[2] - uvs[0]);
    let determinant = d1.x * d2.y - d1.y * d2.x;
    if !(determinant.abs() > 1e-12) {
        return None;
    }
    let inverse = 1.0 / determinant;
    let dpdu = (e1 * d2.y - e2 * d1.y) * inverse;
    let dpdv = (e2 * d1.x - e1 * d2.x) * inverse;
    (dpdu.is_finite() && dpdv.is_finite()).then_some([dpdu, dpdv])
}

/// The textured parameters of a material (each None stays the material's constant).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MaterialTextures {
    pub color: Option<ColorSource>,
    pub ambient: Option<ScalarSource>,
    pub diffuse: Option<ScalarSource>,
    pub specular: Option<ScalarSource>,
    pub shininess: Option<ScalarSource>,
    pub reflection: Option<ScalarSource>,
    pub reflection_color: Option<ColorSource>,
    pub transmission: Option<ScalarSource>,
    pub emission: Option<ColorSource>,
    pub bump: Option<Bump>,
    /// A tangent-space normal map (applied after a bump map).
    pub normal_map: Option<NormalMap>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;

    fn point(p: Vec3) -> TexturePoint {
        TexturePoint::new(p, Vec2::ZERO)
    }

    fn placed(pattern: Pattern) -> PlacedPattern {
        PlacedPattern {
            pattern,
            pattern_from_object: Affine3A::IDENTITY,
        }
    }

    #[test]
    fn color_map_interpolates_sorted_stops() {
        // Written out of order: the loader's map sorts them.
        let map = ColorMap::new(vec![
            (1.0, Vec3::new(0.0, 0.0, 1.0)),
            (0.0, Vec3::new(1.0, 0.0, 0.0)),
            (0.5, Vec3::new(0.0, 1.0, 0.0)),
        ])
        .unwrap();
        assert_eq!(map.at(-1.0), Vec3::X);
        assert_eq!(map.at(0.0), Vec3::X);
        assert!((map.at(0.25) - Vec3::new(0.5, 0.5, 0.0)).length() < 1e-6);
        assert_eq!(map.at(0.5), Vec3::Y);
        assert!((map.at(0.75) - Vec3::new(0.0, 0.5, 0.5)).length() < 1e-6);
        assert_eq!(map.at(2.0), Vec3::Z);
        assert_eq!(map.at(f32::NAN), Vec3::X);
        assert!(ColorMap::new(vec![]).is_none());
        // Two stops at one place: a sharp step.
        let step = ColorMap::new(vec![(0.5, Vec3::ZERO), (0.5, Vec3::ONE)]).unwrap();
        assert_eq!((step.at(0.49), step.at(0.51)), (Vec3::ZERO, Vec3::ONE));
    }

    #[test]
    fn pair_nests_textures() {
        // A checker of (stripes of red and green) and blue.
        let stripes = ColorTexture::Pair {
            pattern: placed(Pattern::Stripes),
            first: ColorSource::Constant(Vec3::X),
            second: ColorSource::Constant(Vec3::Y),
        };
        let checker = ColorTexture::Pair {
            pattern: placed(Pattern::Checker),
            first: ColorSource::Texture(Box::new(stripes)),
            second: ColorSource::Constant(Vec3::Z),
        };
        assert_eq!(checker.at(&point(Vec3::splat(0.5))), Vec3::X);
        assert_eq!(checker.at(&point(Vec3::new(1.5, 1.5, 0.5))), Vec3::Y);
        assert_eq!(checker.at(&point(Vec3::new(1.5, 0.5, 0.5))), Vec3::Z);
    }

    #[test]
    fn layers_paint_over_with_opacity() {
        let layers = ColorTexture::Layers(vec![
            (ColorSource::Constant(Vec3::X), ScalarSource::Constant(1.0)),
            (ColorSource::Constant(Vec3::Z), ScalarSource::Constant(0.25)),
        ]);
        let c = layers.at(&point(Vec3::ZERO));
        assert!((c - Vec3::new(0.75, 0.0, 0.25)).length() < 1e-6);
    }

    #[test]
    fn scalar_texture_maps_to_its_range() {
        let t = ScalarTexture {
            pattern: placed(Pattern::Gradient(Vec3::X)),
            low: 10.0,
            high: 20.0,
        };
        assert_eq!(t.at(&point(Vec3::new(0.5, 0.0, 0.0))), 15.0);
    }

    #[test]
    fn flat_height_leaves_the_normal() {
        // Waves at the origin of pattern space: the gradient vanishes by symmetry.
        let bump = Bump {
            kind: BumpKind::Waves,
            pattern_from_object: Affine3A::IDENTITY,
            amount: 1.0,
        };
        let n = bump.perturb(&point(Vec3::ZERO), Vec3::Z, &Mat3A::IDENTITY, None);
        assert!((n - Vec3::Z).length() < 1e-3);
    }

    #[test]
    fn bump_tilts_the_normal_down_the_slope() {
        // Waves at r = 0.25 + small: h = cos(2πr)/(1+r) falls with r, so on the plane z = 0 at
        // (0.25, 0, 0) the normal tilts toward +x (away from the centre, downhill is outward).
        let bump = Bump {
            kind: BumpKind::Waves,
            pattern_from_object: Affine3A::IDENTITY,
            amount: 0.1,
        };
        let p = Vec3::new(0.25, 0.0, 0.0);
        let n = bump.perturb(&point(p), Vec3::Z, &Mat3A::IDENTITY, None);
        // Analytic slope dh/dr = -2π sin(2πr)/(1+r) - cos(2πr)/(1+r)^2 at r = 1/4.
        let slope = -std::f32::consts::TAU / 1.25;
        let expected = (Vec3::Z - 0.1 * Vec3::new(slope, 0.0, 0.0)).normalize();
        assert!((n - expected).length() < 1e-3, "{n} vs {expected}");
        assert!((n.length() - 1.0).abs() < 1e-5);
        // Zero amount: unchanged.
        let flat = Bump {
            amount: 0.0,
            ..bump
        };
        assert_eq!(
            flat.perturb(&point(p), Vec3::Z, &Mat3A::IDENTITY, None),
            Vec3::Z
        );
    }

    #[test]
    fn bump_patterns_are_deterministic_and_bounded() {
        for kind in [
            BumpKind::Bumps { offset: Vec3::ZERO },
            BumpKind::Dents { offset: Vec3::ZERO },
            BumpKind::Wrinkles { offset: Vec3::ZERO },
            BumpKind::Ripples { seed: 1 },
        ] {
            let bump = Bump {
                kind,
                pattern_from_object: Affine3A::IDENTITY,
                amount: 0.5,
            };
            let at = point(Vec3::new(0.31, 0.77, 0.12));
            let a = bump.perturb(&at, Vec3::Y, &Mat3A::IDENTITY, None);
            assert_eq!(a, bump.perturb(&at, Vec3::Y, &Mat3A::IDENTITY, None));
            assert!((a.length() - 1.0).abs() < 1e-5);
            assert!(a.dot(Vec3::Y) > 0.0, "{:?} flipped the normal", bump.kind);
            assert_ne!(a, Vec3::Y, "{:?} did nothing", bump.kind);
        }
    }

    /// A one-texel normal map of the unit vector `n` (stored as (n + 1) / 2).
    fn constant_map(n: Vec3, scale: f32, uv_transform: Affine3A) -> NormalMap {
        let texel = (n + Vec3::ONE) / 2.0;
        NormalMap {
            image: Arc::new(TextureImage::from_pixels(1, 1, vec![texel]).unwrap()),
            wrap: Wrap::Repeat,
            uv_transform,
            scale,
        }
    }

    #[test]
    fn a_normal_map_rotates_the_normal_into_the_tangent_frame() {
        // Tilted by θ toward the tangent: n' = sin θ t + cos θ n, exactly.
        let (s, c) = 0.5f32.sin_cos();
        let map = constant_map(Vec3::new(s, 0.0, c), 1.0, Affine3A::IDENTITY);
        let tangent = Some(glam::Vec4::new(1.0, 0.0, 0.0, 1.0));
        let n = map.perturb(Vec2::splat(0.3), Vec3::Z, tangent, None);
        assert!((n - Vec3::new(s, 0.0, c)).length() < 1e-6, "{n}");
        // The tangent need not be unit nor perpendicular: it is made so first.
        let skew = Some(glam::Vec4::new(3.0, 0.0, 2.0, 1.0));
        let n = map.perturb(Vec2::ZERO, Vec3::Z, skew, None);
        assert!((n - Vec3::new(s, 0.0, c)).length() < 1e-6, "{n}");
        // Green tilts toward the bitangent w · n × t: +y for w = 1, -y for w = -1.
        let map = constant_map(Vec3::new(0.0, s, c), 1.0, Affine3A::IDENTITY);
        let n = map.perturb(Vec2::ZERO, Vec3::Z, tangent, None);
        assert!((n - Vec3::new(0.0, s, c)).length() < 1e-6, "{n}");
        let mirrored = Some(glam::Vec4::new(1.0, 0.0, 0.0, -1.0));
        let n = map.perturb(Vec2::ZERO, Vec3::Z, mirrored, None);
        assert!((n - Vec3::new(0.0, -s, c)).length() < 1e-6, "{n}");
        // Without tangents, the uv frame: dP/du = -x, dP/dv = +y (u mirrored).
        let frame = Some([-Vec3::X * 2.0, Vec3::Y * 0.5]);
        let n = map.perturb(Vec2::ZERO, Vec3::Z, None, frame);
        assert!((n - Vec3::new(0.0, s, c)).length() < 1e-6, "{n}");
        let red = constant_map(Vec3::new(s, 0.0, c), 1.0, Affine3A::IDENTITY);
        let n = red.perturb(Vec2::ZERO, Vec3::Z, None, frame);
        assert!((n - Vec3::new(-s, 0.0, c)).length() < 1e-6, "{n}");
    }

    #[test]
    fn normal_scale_multiplies_x_and_y_and_a_flat_texel_keeps_the_normal() {
        // glTF: normalize((2 rgb - 1) * (scale, scale, 1)).
        let (s, c) = 0.5f32.sin_cos();
        let map = constant_map(Vec3::new(s, 0.0, c), 0.5, Affine3A::IDENTITY);
        let tangent = Some(glam::Vec4::new(0.0, 1.0, 0.0, 1.0));
        let normal = Vec3::X;
        let n = map.perturb(Vec2::ZERO, normal, tangent, None);
        let expected = (Vec3::Y * 0.5 * s + normal * c).normalize();
        assert!((n - expected).length() < 1e-6, "{n} vs {expected}");
        let flat = constant_map(Vec3::Z, 2.0, Affine3A::IDENTITY);
        assert!((flat.perturb(Vec2::ZERO, normal, tangent, None) - normal).length() < 1e-6);
    }

    #[test]
    fn a_rotated_texture_turns_the_tangent_frame_with_it() {
        // The image turned 90 degrees in uv (image u = -surface v, image v = surface u): the
        // map's x axis lies along -dP/dv, its y along dP/du.
        let quarter = Affine3A::from_cols(
            Vec3::Y.into(),
            Vec3::NEG_X.into(),
            Vec3::Z.into(),
            Vec3::ZERO.into(),
        );
        let (s, c) = 0.4f32.sin_cos();
        let map = constant_map(Vec3::new(s, 0.0, c), 1.0, quarter);
        let tangent = Some(glam::Vec4::new(1.0, 0.0, 0.0, 1.0));
        let n = map.perturb(Vec2::ZERO, Vec3::Z, tangent, None);
        // mapped = quarter (u, v) = (-v, u): image u grows as surface v falls (-y).
        assert!((n - Vec3::new(0.0, -s, c)).length() < 1e-6, "{n}");
        let green = constant_map(Vec3::new(0.0, s, c), 1.0, quarter);
        let n = green.perturb(Vec2::ZERO, Vec3::Z, tangent, None);
        assert!((n - Vec3::new(s, 0.0, c)).length() < 1e-6, "{n}");
    }

    #[test]
    fn uv_derivatives_recover_a_linear_map() {
        // P(u, v) = origin + u a + v b: dP/du = a and dP/dv = b whatever corners are chosen.
        let (origin, a, b) = (
            Vec3::new(1.0, -2.0, 0.5),
            Vec3::new(2.0, 0.5, 0.0),
            Vec3::new(-0.5, 3.0, 1.0),
        );
        let uvs = [
            Vec2::new(0.1, 0.2),
            Vec2::new(0.9, 0.3),
            Vec2::new(0.4, 1.1),
        ];
        let positions = uvs.map(|uv| origin + a * uv.x + b * uv.y);
        let [dpdu, dpdv] = uv_derivatives(positions, uvs).unwrap();
        assert!(
            (dpdu - a).length() < 1e-5 && (dpdv - b).length() < 1e-5,
            "{dpdu} {dpdv}"
        );
        // Collinear uvs have no derivatives.
        let flat = [Vec2::ZERO, Vec2::ONE, Vec2::splat(2.0)];
        assert_eq!(uv_derivatives(positions, flat), None);
    }

    #[test]
    fn uv_frame_bump_is_the_normal_of_the_displaced_surface() {
        // P = (s u, t v, 0) displaced by amount h, h = gu u + gv v: the surface
        // z = amount (gu x / s + gv y / t), whose normal is (-amount gu / s, -amount gv / t, 1).
        let (s, t, gu, gv, amount) = (2.0f32, 0.5f32, 0.3f32, -0.2f32, 0.7f32);
        let frame = [Vec3::X * s, Vec3::Y * t];
        let expected = Vec3::new(-amount * gu / s, -amount * gv / t, 1.0).normalize();
        let got = uv_frame_perturb(Vec3::Z, frame, gu, gv, amount);
        assert!((got - expected).length() < 1e-6, "{got} vs {expected}");
        // Mirrored uvs (dP/du x dP/dv = -z) describe the same displacement of the +z side.
        let mirrored = [Vec3::X * s, -Vec3::Y * t];
        let expected = Vec3::new(-amount * gu / s, amount * gv / t, 1.0).normalize();
        let got = uv_frame_perturb(Vec3::Z, mirrored, gu, gv, amount);
        assert!((got - expected).length() < 1e-6, "{got} vs {expected}");
    }
}
