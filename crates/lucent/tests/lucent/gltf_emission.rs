//! Textured emission as a light: a glowing quad whose emissiveTexture is red on one half and blue
//! on the other lights a Lambertian floor, and the floor's radiance, estimated by light sampling
//! alone, by BSDF sampling alone (the quad hidden from light sampling, as textured emitters were
//! before they were sampled) and by both under MIS, agrees with a brute-force quadrature of the
//! irradiance over the quad's texels, each within five of its estimated standard errors. The
//! same with the quad's left half cut away (alphaMode MASK): the hole emits nothing for either
//! strategy.

use crate::common::{base64, build_and_render, TempDir};
use crate::gltf_textures::{png_uri, quaternion, Quad};
use glam::{Affine3A, Quat, Vec3};
use lucent::bsdf::BsdfModel;
use lucent::film::AovSet;
use lucent::render::Settings;
use lucent::sampling::{Filter, FilterKind};
use lucent::scene::Scene;
use lucent::shape::{Shape, Transformed};
use lucent::texture::ColorSource;
use lucent::transport::{IntegratorKind, PathOptions};
use std::sync::Arc;

/// Height of the glowing quad, its half-size, its emissive strength; the floor's reflectance.
const HEIGHT: f32 = 0.6;
const HALF: f32 = 0.3;
const STRENGTH: f32 = 3.0;
const RHO: f32 = 0.8;
/// Image size: pixels 0.2 wide over [-1.2, 1.2]².
const SIZE: usize = 12;

/// The floor quad [-1, 1]² (material 0) and the glowing quad facing down at HEIGHT (half-size
/// HALF: the plain quad turned half a turn about x and scaled), its emissiveTexture a 2 × 1
/// image, red | blue, clamped; an orthographic camera looking down. `masked`: the quad's base
/// colour alpha is a clamped 2 × 1 image, 0 | 1, read bilinearly and cut at 0.5 (MASK), so
/// its half x < 0 is a hole. Not `textured`: the emission is the constant factor alone.
fn scene(masked: bool, textured: bool) -> String {
    let (bytes, views, accessors, attributes) = Quad::plain().data();
    let count = accessors.matches("bufferView").count();
    let image = png_uri(2, 1, &[[255, 0, 0, 255], [0, 0, 255, 255]]);
    let alpha = png_uri(2, 1, &[[255, 255, 255, 0], [255, 255, 255, 255]]);
    let emissive_texture = if textured {
        r#""emissiveTexture": {"index": 0}, "#
    } else {
        ""
    };
    let mask = if masked {
        r#""pbrMetallicRoughness": {"baseColorTexture": {"index": 1}}, "alphaMode": "MASK", "alphaCutoff": 0.5, "#
    } else {
        ""
    };
    let down = quaternion(Quat::from_rotation_x(std::f32::consts::PI));
    format!(
        r#"{{
  "asset": {{"version": "2.0"}},
  "extensionsUsed": ["KHR_materials_emissive_strength"],
  "scene": 0, "scenes": [{{"nodes": [0, 1, 2]}}],
  "nodes": [
    {{"mesh": 0}},
    {{"camera": 0, "translation": [0, 0, 5]}},
    {{"mesh": 1, "translation": [0, 0, {HEIGHT}], "rotation": {down}, "scale": [{HALF}, {HALF}, {HALF}]}}
  ],
  "meshes": [
    {{"primitives": [{{"attributes": {{{attributes}}}, "indices": {indices}, "material": 0}}]}},
    {{"primitives": [{{"attributes": {{{attributes}}}, "indices": {indices}, "material": 1}}]}}
  ],
  "materials": [
    {{"pbrMetallicRoughness": {{"metallicFactor": 0}}}},
    {{{mask}{emissive_texture}"emissiveFactor": [1, 1, 1], "extensions": {{"KHR_materials_emissive_strength": {{"emissiveStrength": {STRENGTH}}}}}}}
  ],
  "textures": [{{"source": 0, "sampler": 0}}, {{"source": 1, "sampler": 0}}],
  "images": [{{"uri": "{image}"}}, {{"uri": "{alpha}"}}],
  "samplers": [{{"wrapS": 33071, "wrapT": 33071}}],
  "cameras": [{{"type": "orthographic", "orthographic": {{"xmag": 1.2, "ymag": 1.2, "znear": 0.1, "zfar": 10}}}}],
  "buffers": [{{"byteLength": {length}, "uri": "data:application/octet-stream;base64,{data}"}}],
  "bufferViews": [{views}],
  "accessors": [{accessors}]
}}"#,
        indices = count - 1,
        length = bytes.len(),
        data = base64(&bytes),
    )
}

/// The quad's radiance at world x on it: the image read bilinearly at u = (x / HALF + 1) / 2
/// (texel centres at u = 1/4 and 3/4, clamped beyond), red to blue, times the strength; white
/// times the strength where not `textured`.
fn radiance_at(x: f32, textured: bool) -> Vec3 {
    if !textured {
        return Vec3::splat(STRENGTH);
    }
    let u = (x / HALF + 1.0) / 2.0;
    let s = ((u - 0.25) / 0.5).clamp(0.0, 1.0);
    Vec3::new(1.0 - s, 0.0, s) * STRENGTH
}

/// The floor's radiance ρ/π E at (x, y), E = ∫ L h² / r⁴ dA over the quad (both cosines h / r),
/// by the midpoint rule on `cells`² cells; `masked`: over its half x > 0 only.
fn floor_radiance(x: f32, y: f32, cells: usize, masked: bool, textured: bool) -> Vec3 {
    let step = 2.0 * HALF / cells as f32;
    let mut e = Vec3::ZERO;
    for i in 0..cells {
        let qx = -HALF + (i as f32 + 0.5) * step;
        if masked && qx < 0.0 {
            continue;
        }
        let light = radiance_at(qx, textured);
        for j in 0..cells {
            let qy = -HALF + (j as f32 + 0.5) * step;
            let r2 = (qx - x).powi(2) + (qy - y).powi(2) + HEIGHT * HEIGHT;
            e += light * (HEIGHT * HEIGHT / (r2 * r2) * step * step);
        }
    }
    e * (RHO / std::f32::consts::PI)
}

fn luminance(c: Vec3) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

/// Pixel means and variances (of their luminance) at `spp`, direct light only.
fn render(scene: &Scene, spp: u32, mis: bool) -> (Vec<Vec3>, Vec<f32>) {
    let mut scene = scene.clone();
    scene.width = SIZE as u32;
    scene.height = SIZE as u32;
    scene.sampling.filter = Filter {
        kind: FilterKind::Box,
        radius: 0.5,
    };
    let settings = Settings {
        spp,
        max_depth: 2,
        threads: 2,
        integrator: IntegratorKind::Path,
        aovs: AovSet {
            variance: true,
            ..AovSet::default()
        },
        path: PathOptions { mis, ..scene.path },
        ..Settings::for_scene(&scene)
    };
    let film = build_and_render(&scene, &settings, None).unwrap().0;
    (film.pixels, film.variance)
}

#[test]
fn a_textured_emitter_is_light_sampled_and_agrees_with_bsdf_sampling() {
    check(false, true);
}

/// Light sampling picks points in the hole too (the density is by area), and they must send
/// nothing, as bounce rays pass the hole: before, the cut-away red half lit the floor under
/// light sampling alone. A constant emission with holes is read at the sampled point too.
#[test]
fn an_emitter_with_holes_emits_nothing_from_them_for_either_strategy() {
    check(true, true);
    check(true, false);
}

fn check(masked: bool, textured: bool) {
    let dir = TempDir::new("textured-emission");
    let mut loaded = dir.load("glow.gltf", &scene(masked, textured));
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    for material in &mut loaded.scene.materials {
        if material.emission == Vec3::ZERO {
            material.bsdf = Some(Arc::new(BsdfModel::Diffuse {
                reflectance: ColorSource::Constant(Vec3::splat(RHO)),
            }));
        }
    }
    // The glowing triangles wrapped in a transform: light sampling does not see them, bounce
    // rays do (the estimator before textured emitters were sampled).
    let mut hidden = loaded.scene.clone();
    let glowing: Vec<bool> = hidden
        .shape_material
        .iter()
        .map(|&m| hidden.materials[m as usize].emission != Vec3::ZERO)
        .collect();
    assert_eq!(glowing.iter().filter(|g| **g).count(), 2);
    for (shape, glows) in hidden.shapes.iter_mut().zip(&glowing) {
        if *glows {
            let inner = std::mem::replace(
                shape,
                Shape::Plane(lucent::shape::Plane::new(Vec3::ZERO, Vec3::Z).unwrap()),
            );
            *shape = Shape::Transformed(Box::new(
                Transformed::new(inner, Affine3A::IDENTITY).unwrap(),
            ));
        }
    }
    let light_only = render(&loaded.scene, 256, false);
    let both = render(&loaded.scene, 256, true);
    let bsdf_only = render(&hidden, 4096, true);
    // Floor pixels beside the quad (whose footprint is |x|, |y| < 0.3 seen from above): pixel
    // (i, r) covers x in [-1.2 + 0.2 i, -1.0 + 0.2 i], y in [1.0 - 0.2 r, 1.2 - 0.2 r]; the
    // quadrature averages the pixel's 8 × 8 points (the box filter's mean).
    let mut checked = 0;
    for (i, r) in [
        (2usize, 5usize),
        (3, 3),
        (8, 6),
        (9, 2),
        (5, 8),
        (6, 9),
        (2, 9),
    ] {
        let (x0, y0) = (-1.2 + 0.2 * i as f32, 1.0 - 0.2 * r as f32);
        let mut exact = Vec3::ZERO;
        for a in 0..8 {
            for b in 0..8 {
                let x = x0 + 0.2 * (a as f32 + 0.5) / 8.0;
                let y = y0 + 0.2 * (b as f32 + 0.5) / 8.0;
                exact += floor_radiance(x, y, 120, masked, textured) / 64.0;
            }
        }
        let k = r * SIZE + i;
        for (name, (pixels, variance)) in [
            ("light sampling", &light_only),
            ("MIS", &both),
            ("BSDF sampling", &bsdf_only),
        ] {
            let got = luminance(pixels[k]);
            let sigma = variance[k].max(0.0).sqrt();
            let want = luminance(exact);
            assert!(
                (got - want).abs() <= 5.0 * sigma + 0.005 * want,
                "{name}, pixel ({i}, {r}): {got} vs {want} (σ {sigma})"
            );
            // Red on the left of the quad, blue on its right: the colour follows the texture
            // (where one clearly dominates).
            let c = pixels[k];
            if name != "BSDF sampling" && (exact.x - exact.z).abs() > 0.3 * exact.max_element() {
                assert!(
                    (c.x > c.z) == (exact.x > exact.z),
                    "{name} ({i}, {r}): {c} vs {exact}"
                );
            }
        }
        checked += 1;
    }
    assert_eq!(checked, 7);
    // Light sampling alone is far less noisy than BSDF sampling at 16 times the samples: the
    // texture is sampled where it glows.
    let k = 5 * SIZE + 2;
    assert!(
        light_only.1[k] < bsdf_only.1[k],
        "{} vs {}",
        light_only.1[k],
        bsdf_only.1[k]
    );
}
