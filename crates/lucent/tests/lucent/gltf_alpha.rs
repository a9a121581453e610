//! glTF alpha coverage in the path tracer and COLOR_0's alpha: a MASK cut-out lets the path
//! tracer's light-sampling shadow rays through where its alpha is under the cutoff (the floor
//! below a checker-masked leaf is lit to the closed form under the holes and black under the
//! opaque texels), a fully cut leaf leaves a path-traced image as if it were not there (no light
//! counted twice by the two strategies), and a MASK quad whose vertex alpha ramps across it
//! keeps exactly the part where the product of the alphas reaches the cutoff.

use crate::common::{base64, build_and_render, TempDir};
use crate::gltf_textures::{png_uri, quaternion, scene_json, Quad};
use glam::{Quat, Vec3};
use lucent::bsdf::BsdfModel;
use lucent::format::Loaded;
use lucent::render::Settings;
use lucent::texture::ColorSource;
use lucent::transport::IntegratorKind;
use std::sync::Arc;

/// The linear pixels of a `size` × `size` render.
fn render(
    loaded: &Loaded,
    integrator: IntegratorKind,
    size: u32,
    spp: u32,
    depth: u32,
) -> Vec<Vec3> {
    let mut scene = loaded.scene.clone();
    scene.width = size;
    scene.height = size;
    scene.integrator = integrator;
    let settings = Settings {
        spp,
        max_depth: depth,
        threads: 2,
        integrator,
        ..Settings::for_scene(&scene)
    };
    build_and_render(&scene, &settings, None).unwrap().0.pixels
}

/// The floor quad [-1, 1]² (material 0) and, when `leaf`, the same quad scaled by 1/2 at
/// height 1/2 (material 1: MASK, its base colour texture `image`, clamped), a directional light
/// of irradiance 2 from `to_light`, an orthographic camera looking down at [-1.2, 1.2]², and
/// when `glow` a glowing quad (material 2, radiance 4) facing down at height 1.5.
fn leaf_scene(image: &str, leaf: bool, glow: bool, to_light: Vec3) -> String {
    let (bytes, views, accessors, attributes) = Quad::plain().data();
    let count = accessors.matches("bufferView").count();
    let rotation = Quat::from_rotation_arc(Vec3::Z, to_light.normalize());
    let mut more = String::new();
    let mut extra_nodes = String::new();
    for (on, node) in [
        (
            leaf,
            r#"{"mesh": 1, "translation": [0, 0, 0.5], "scale": [0.5, 0.5, 0.5]}"#,
        ),
        (
            glow,
            r#"{"mesh": 2, "translation": [0.2, 0, 1.5], "rotation": [1, 0, 0, 0], "scale": [0.4, 0.4, 0.4]}"#,
        ),
    ] {
        if on {
            more.push_str(&format!(", {}", 3 + extra_nodes.matches("mesh").count()));
            extra_nodes.push_str(&format!(", {node}"));
        }
    }
    let light = r#", "extensions": {"KHR_lights_punctual": {"light": 0}}"#;
    format!(
        r#"{{
  "asset": {{"version": "2.0"}},
  "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_emissive_strength"],
  "scene": 0, "scenes": [{{"nodes": [0, 1, 2{more}]}}],
  "nodes": [
    {{"mesh": 0}},
    {{"camera": 0, "translation": [0, 0, 5]}},
    {{"rotation": {rotation}{light}}}{extra_nodes}
  ],
  "meshes": [
    {{"primitives": [{{"attributes": {{{attributes}}}, "indices": {indices}, "material": 0}}]}},
    {{"primitives": [{{"attributes": {{{attributes}}}, "indices": {indices}, "material": 1}}]}},
    {{"primitives": [{{"attributes": {{{attributes}}}, "indices": {indices}, "material": 2}}]}}
  ],
  "materials": [
    {{"pbrMetallicRoughness": {{"metallicFactor": 0}}}},
    {{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 0}}, "metallicFactor": 0}}, "alphaMode": "MASK", "doubleSided": true}},
    {{"emissiveFactor": [1, 1, 1], "extensions": {{"KHR_materials_emissive_strength": {{"emissiveStrength": 4}}}}}}
  ],
  "textures": [{{"source": 0, "sampler": 0}}], "images": [{{"uri": "{image}"}}],
  "samplers": [{{"wrapS": 33071, "wrapT": 33071}}],
  "cameras": [{{"type": "orthographic", "orthographic": {{"xmag": 1.2, "ymag": 1.2, "znear": 0.1, "zfar": 10}}}}],
  "extensions": {{"KHR_lights_punctual": {{"lights": [{{"type": "directional", "intensity": 2}}]}}}},
  "buffers": [{{"byteLength": {length}, "uri": "data:application/octet-stream;base64,{data}"}}],
  "bufferViews": [{views}],
  "accessors": [{accessors}]
}}"#,
        rotation = quaternion(rotation),
        indices = count - 1,
        length = bytes.len(),
        data = base64(&bytes),
    )
}

/// The floor made Lambertian of reflectance `rho` (the glTF floor's material, the one without a
/// coverage), so its radiance has a closed form.
fn lambert_floor(loaded: &mut Loaded, rho: Vec3) {
    for material in &mut loaded.scene.materials {
        if material
            .bsdf
            .as_ref()
            .is_some_and(|b| b.coverage().is_none())
            && material.emission == Vec3::ZERO
        {
            material.bsdf = Some(Arc::new(BsdfModel::Diffuse {
                reflectance: ColorSource::Constant(rho),
            }));
        }
    }
}

/// An 8 × 8 checker of 4 × 4-texel blocks: alpha 0 where exactly one of column < 4 and row < 4
/// holds (the top right and bottom left blocks), else 255.
fn checker_alpha() -> String {
    let pixels: Vec<[u8; 4]> = (0..64)
        .map(|i| {
            let (x, y) = (i % 8, i / 8);
            let hole = (x < 4) != (y < 4);
            [60, 160, 60, if hole { 0 } else { 255 }]
        })
        .collect();
    png_uri(8, 8, &pixels)
}

/// The light from 45° toward +x: the leaf (world [-0.5, 0.5]², height 1/2) shadows the floor
/// half a unit toward -x, so floor points x in [-1, -0.5] (beside the leaf seen from above)
/// receive their light through leaf points x + 1/2 in [-0.5, 0], the leaf's left image
/// columns: above y = 0 its top left block (opaque), below it its bottom left block (a hole).
/// With depth 2 (direct light only) and one sample at each pixel centre, the floor's radiance
/// is deterministic: ρ/π · E cos 45° where the light gets through, 0 where it does not (the
/// only tolerance is rounding).
#[test]
fn path_traced_shadow_rays_pass_mask_cut_outs() {
    let dir = TempDir::new("mask-shadow");
    let to_light = Vec3::new(1.0, 0.0, 1.0);
    let rho = Vec3::new(0.8, 0.7, 0.6);
    let mut loaded = dir.load(
        "leaf.gltf",
        &leaf_scene(&checker_alpha(), true, false, to_light),
    );
    lambert_floor(&mut loaded, rho);
    let size = 48usize;
    let expected = rho / std::f32::consts::PI * 2.0 * std::f32::consts::FRAC_1_SQRT_2;
    for integrator in [IntegratorKind::Path, IntegratorKind::Whitted] {
        let pixels = render(&loaded, integrator, size as u32, 1, 2);
        // Pixel (i, r) sees the floor at x = -1.2 + 0.05 (i + 1/2), y = 1.2 - 0.05 (r + 1/2);
        // columns 5..=11 are x in [-0.925, -0.625] (leaf columns 0.6 to 3 of the image, within
        // the left blocks, away from the bilinear blend at column 3.5 to 4.5), rows 16..=21 are
        // y in [0.125, 0.375] (image rows 1 to 3), rows 26..=31 are y in [-0.375, -0.125]
        // (image rows 5 to 7).
        for i in 5..=11 {
            for r in 16..=21 {
                let p = pixels[r * size + i];
                assert_eq!(
                    p,
                    Vec3::ZERO,
                    "{integrator:?}: under an opaque texel ({i}, {r})"
                );
            }
            for r in 26..=31 {
                let p = pixels[r * size + i];
                if integrator == IntegratorKind::Path {
                    assert!(
                        (p - expected).abs().max_element() <= 1e-5,
                        "under a hole ({i}, {r}): {p} vs {expected}"
                    );
                } else {
                    assert!(
                        p.max_element() > 0.1,
                        "Whitted under a hole ({i}, {r}): {p}"
                    );
                }
            }
        }
    }
}

/// A leaf cut away entirely (alpha 0 in every texel) under an emissive quad light and a
/// directional light: the path-traced image equals the one without the leaf. Light through the
/// hole is found by both strategies (a shadow ray to a sampled point of the glowing quad, and
/// a bounce that goes on past the hole as the same ray, keeping its BSDF density), so with the
/// hole invisible to both the multiple-importance weights still sum to one; a hole seen by one
/// strategy only would count the glow once too often or not at all. The random numbers are the
/// same (a hole takes none), so the images agree to rounding at 4 samples and depth 8.
#[test]
fn a_fully_cut_leaf_leaves_the_path_traced_image_as_it_was() {
    let dir = TempDir::new("mask-mis");
    let clear = png_uri(1, 1, &[[60, 160, 60, 0]]);
    let to_light = Vec3::new(0.3, 0.2, 1.0);
    let scene = |leaf: bool| leaf_scene(&clear, leaf, true, to_light);
    let with = dir.load("with.gltf", &scene(true));
    let without = dir.load("without.gltf", &scene(false));
    assert_eq!(
        with.scene.shapes.len(),
        without.scene.shapes.len() + 2,
        "the leaf's two triangles"
    );
    let size = 24u32;
    let a = render(&with, IntegratorKind::Path, size, 4, 8);
    let b = render(&without, IntegratorKind::Path, size, 4, 8);
    let lit = b.iter().filter(|c| c.max_element() > 0.01).count();
    assert!(lit > 200, "{lit}");
    for (x, y) in a.iter().zip(&b) {
        assert!((*x - *y).abs().max_element() <= 1e-5, "{x} vs {y}");
    }
}

/// A MASK quad (white, lit from the camera's side) whose COLOR_0 alpha is 0 on its left edge
/// and 1 on its right (alpha = (x + 1) / 2, which interpolation reproduces on both triangles):
/// with the cutoff 0.5 the part x ≥ 0 remains, and with a base colour texture of alpha 0.8 too
/// the part 0.8 (x + 1) / 2 ≥ 0.5, x ≥ 0.25. Pixel centres of a 48-pixel view of [-1.2, 1.2]
/// lie at x = -1.2 + 0.05 (i + 1/2): the quad's 40 rows by 20 columns (x from 0.025), and by 15
/// (x from 0.275), in both integrators.
#[test]
fn vertex_alpha_multiplies_the_mask_coverage() {
    let dir = TempDir::new("vertex-alpha");
    let quad = Quad {
        colors: Some([
            [1.0, 1.0, 1.0, 0.0],
            [1.0, 1.0, 1.0, 1.0],
            [1.0, 1.0, 1.0, 1.0],
            [1.0, 1.0, 1.0, 0.0],
        ]),
        ..Quad::plain()
    };
    let plain = r#"{"pbrMetallicRoughness": {"metallicFactor": 0, "roughnessFactor": 1}, "alphaMode": "MASK"}"#;
    let textured = r#"{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0, "roughnessFactor": 1}, "alphaMode": "MASK"}"#;
    let image = png_uri(1, 1, &[[255, 255, 255, 204]]);
    let extra = format!(r#", "textures": [{{"source": 0}}], "images": [{{"uri": "{image}"}}]"#);
    for (material, extra, columns) in [(plain, "", 20usize), (textured, extra.as_str(), 15)] {
        let loaded = dir.load(
            "alpha.gltf",
            &scene_json(&quad, Quat::IDENTITY, material, extra, Vec3::Z),
        );
        for integrator in [IntegratorKind::Whitted, IntegratorKind::Path] {
            let pixels = render(&loaded, integrator, 48, 1, 4);
            let shown = pixels.iter().filter(|c| c.max_element() > 0.01).count();
            assert_eq!(shown, 40 * columns, "{integrator:?}, {columns} columns");
            // The part kept is the right one: the first column kept is x = 0.025 or 0.275.
            let first = 48 - 4 - columns;
            let row = &pixels[24 * 48..25 * 48];
            assert!(row[first].max_element() > 0.01 && row[first - 1].max_element() <= 0.01);
        }
    }
}

/// The cut-out example loads without warnings, its leaf and ramp carry a coverage, and it
/// renders lit and finite in both integrators.
#[test]
fn the_cutout_example_renders_with_holes_in_its_shadow() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/gltf-cutouts.gltf");
    let loaded = lucent::format::load(&path).unwrap();
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    let covered = loaded
        .scene
        .materials
        .iter()
        .filter(|m| m.bsdf.as_ref().is_some_and(|b| b.coverage().is_some()))
        .count();
    assert_eq!(covered, 2);
    for integrator in [IntegratorKind::Whitted, IntegratorKind::Path] {
        let pixels = render(&loaded, integrator, 48, 2, 4);
        assert!(pixels.iter().all(|p| p.is_finite()));
        assert!(pixels.iter().filter(|p| p.max_element() > 0.05).count() > 500);
    }
}
