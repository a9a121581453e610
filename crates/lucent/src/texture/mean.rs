//! Estimates of a colour texture's mean, for the path tracer's pick of emitters by power (only
//! the odds of the pick depend on them, never a pixel's expected value): over the whole texture,
//! and over the part of it one triangle shows.

use super::{ColorSource, ColorTexture, Projection, TexturePoint};
use glam::{Vec2, Vec3};

/// The mean of an emission texture: an image's mean texel, else the mean of its value at the
/// corners and middle of the unit uv square (an estimate for the pick by power).
pub fn mean_emission(texture: &ColorSource) -> Vec3 {
    if let ColorSource::Texture(t) = texture {
        if let ColorTexture::Image { image, .. } = &**t {
            let pixels = image.pixels();
            if !pixels.is_empty() {
                let sum: Vec3 = pixels.iter().copied().sum();
                return sum / pixels.len() as f32;
            }
        }
    }
    let at = |u: f32, v: f32| texture.at(&TexturePoint::new(Vec3::ZERO, Vec2::new(u, v)));
    (at(0.0, 0.0) + at(1.0, 0.0) + at(0.0, 1.0) + at(1.0, 1.0) + at(0.5, 0.5)) / 5.0
}

/// An estimate of an emission texture's mean over the part of it a triangle shows (vertices
/// `points`, texture coordinates `uvs`), for the pick by power only: for an image read at the
/// surface uv, the texture's mean at the centroids of n² equal sub-triangles of its uv
/// triangle (n from its area in texels, 2 to 32), kept at least a twentieth of `whole`, the
/// whole texture's mean (a bright spot between the points still gets samples); else `whole`.
/// A mesh whose texture glows in a few places then sends its light samples there.
pub fn shown_emission(
    points: [Vec3; 3],
    uvs: [Vec2; 3],
    texture: &ColorSource,
    whole: Vec3,
) -> Vec3 {
    let ColorSource::Texture(t) = texture else {
        return whole;
    };
    let ColorTexture::Image {
        image,
        projection: Projection::Uv,
        ..
    } = &**t
    else {
        return whole;
    };
    let [uv0, uv1, uv2] = uvs;
    let (width, height) = image.size();
    let texels = 0.5 * (uv1 - uv0).perp_dot(uv2 - uv0).abs() * (width * height) as f32;
    if !texels.is_finite() {
        return whole;
    }
    let n = (2.0 * texels).sqrt().ceil().clamp(2.0, 32.0) as usize;
    let [p0, p1, p2] = points;
    let at = |b1: f32, b2: f32| {
        let b0 = 1.0 - b1 - b2;
        let point = p0 * b0 + p1 * b1 + p2 * b2;
        texture.at(&TexturePoint::new(point, uv0 * b0 + uv1 * b1 + uv2 * b2))
    };
    let step = 1.0 / n as f32;
    let mut sum = Vec3::ZERO;
    for i in 0..n {
        for j in 0..n - i {
            let (a, b) = (i as f32, j as f32);
            sum += at((a + 1.0 / 3.0) * step, (b + 1.0 / 3.0) * step);
            if i + j + 1 < n {
                sum += at((a + 2.0 / 3.0) * step, (b + 2.0 / 3.0) * step);
            }
        }
    }
    (sum / (n * n) as f32).max(whole / 20.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image_texture(width: usize, height: usize, pixels: Vec<Vec3>) -> ColorSource {
        use crate::texture::image::{TextureImage, Wrap};
        let image = TextureImage::from_pixels(width, height, pixels).unwrap();
        ColorSource::Texture(Box::new(ColorTexture::Image {
            image: std::sync::Arc::new(image),
            projection: Projection::Uv,
            wrap: Wrap::Clamp,
            pattern_from_object: glam::Affine3A::IDENTITY,
        }))
    }

    /// The triangle in z = 0 whose vertices are its uvs.
    fn shown(uvs: [Vec2; 3], texture: &ColorSource, whole: Vec3) -> Vec3 {
        shown_emission(uvs.map(|t| t.extend(0.0)), uvs, texture, whole)
    }

    /// A triangle's share of an emission texture: exact for a linear ramp (the centroid rule on
    /// equal sub-triangles integrates a linear function exactly: the ramp's value at the
    /// triangle's centroid); a small triangle on a lone bright texel gets nearly its value, one
    /// far from it a twentieth of the whole texture's mean; a constant its value.
    #[test]
    fn a_triangle_is_picked_by_the_emission_it_shows() {
        // 4 × 1 texels 0, 1, 2, 3: between the texel centres (u = 1/8 to 7/8) the value is 4u - 1/2.
        let ramp = image_texture(4, 1, (0..4).map(|i| Vec3::splat(i as f32)).collect());
        let whole = mean_emission(&ramp);
        assert_eq!(whole, Vec3::splat(1.5));
        let uvs = [
            Vec2::new(0.2, 0.2),
            Vec2::new(0.5, 0.2),
            Vec2::new(0.3, 0.8),
        ];
        let centroid = (0.2 + 0.5 + 0.3) / 3.0;
        let got = shown(uvs, &ramp, whole);
        assert!(
            (got - Vec3::splat(4.0 * centroid - 0.5))
                .abs()
                .max_element()
                < 1e-4,
            "{got}"
        );
        // 8 × 8 black texels but one of 10 at column 5, row 2 from the top: its centre is at
        // u = v = 5.5 / 8 = 0.6875.
        let mut pixels = vec![Vec3::ZERO; 64];
        pixels[2 * 8 + 5] = Vec3::splat(10.0);
        let spot = image_texture(8, 8, pixels);
        let whole = mean_emission(&spot);
        let c = 0.6875;
        let on = [
            Vec2::new(c - 0.008, c - 0.008),
            Vec2::new(c + 0.008, c - 0.008),
            Vec2::new(c, c + 0.008),
        ];
        let got = shown(on, &spot, whole);
        assert!(got.x > 8.0 && got.x <= 10.0, "{got}");
        let off = [
            Vec2::new(0.05, 0.05),
            Vec2::new(0.2, 0.05),
            Vec2::new(0.1, 0.2),
        ];
        assert_eq!(shown(off, &spot, whole), whole / 20.0);
        let constant = ColorSource::Constant(Vec3::ONE);
        assert_eq!(shown(on, &constant, Vec3::ONE), Vec3::ONE);
    }
}
