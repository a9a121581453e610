//! `lucent convert model.gltf -o scene.yaml` for what the native format gained for it: normal
//! maps (with the mesh's tangents, given or computed, written as PLY `tx ty tz tw`),
//! KHR_texture_transform (a texture's `transform:`, the inverse of the glTF uv map) and COLOR_0
//! times a base colour factor or texture (`product:`). Each glTF is rendered directly and from
//! its converted scene in both integrators; the orthographic camera looks straight down on an
//! unrotated quad, so the two agree bit for bit wherever the native scene reads the same
//! numbers (a rotated texture transform is read back as the inverse of its inverse: equal up
//! to rounding, so those compare within a tolerance).

use crate::common::TempDir;
use crate::gltf_textures::{png_uri, render, scene_json, Quad};
use glam::{Quat, Vec3};
use lucent::format;
use lucent::transport::IntegratorKind;

/// Converts `json`, checks that the YAML holds each of `written`, and renders the glTF and the
/// converted scene in both integrators: their pixels must agree within `tolerance`, relative
/// above 1 (0: bit for bit). The direct Whitted render and the YAML text.
fn converts_to_the_same_image(
    dir: &TempDir,
    name: &str,
    json: &str,
    written: &[&str],
    tolerance: f32,
) -> (Vec<Vec3>, String) {
    let gltf = dir.write(&format!("{name}.gltf"), json);
    let yaml = dir.0.join(format!("{name}.yaml"));
    let warnings = lucent::format::gltf::convert::convert(&gltf, &yaml)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(warnings.is_empty(), "{name}: {warnings:?}");
    let text = std::fs::read_to_string(&yaml).unwrap();
    for w in written {
        assert!(text.contains(w), "{name}: `{w}` not in\n{text}");
    }
    let direct = format::load(&gltf).unwrap();
    let native = format::load(&yaml).unwrap_or_else(|e| panic!("{name}: {e}\n{text}"));
    assert!(native.warnings.is_empty(), "{name}: {:?}", native.warnings);
    let mut whitted = Vec::new();
    for integrator in [IntegratorKind::Whitted, IntegratorKind::Path] {
        let a = render(&direct, integrator, 32);
        let b = render(&native, integrator, 32);
        if tolerance == 0.0 {
            assert!(
                a == b,
                "{name}, {integrator:?}: the converted scene differs"
            );
        } else {
            for (p, q) in a.iter().zip(&b) {
                assert!(
                    (*p - *q).abs().max_element() <= tolerance * q.max_element().max(1.0),
                    "{name}, {integrator:?}: {p} vs {q}"
                );
            }
        }
        if integrator == IntegratorKind::Whitted {
            whitted = a;
        }
    }
    (whitted, text)
}

fn textures(image: &str) -> String {
    format!(r#", "textures": [{{"source": 0}}], "images": [{{"uri": "{image}"}}]"#)
}

/// A normal-mapped quad converts with its normal map (`normal_map:`, the image as EXR, the
/// scale, the texture transform) and its tangents (given TANGENT, mirrored with w = -1, or
/// computed from the uvs, all written to the PLY file), and renders the same.
#[test]
fn convert_writes_normal_maps_and_the_tangents_they_use() {
    let dir = TempDir::new("convert-normal-map");
    // A 2 x 1 map: a tilt toward +u and one toward +v, so the frame's orientation shows.
    let image = png_uri(2, 1, &[[230, 128, 200, 255], [128, 40, 210, 255]]);
    let to_light = Vec3::new(0.4, 0.35, 1.0);
    let cases: [(&str, Quad, &str); 4] = [
        ("computed", Quad::plain(), r#""scale": 1"#),
        (
            "given",
            Quad {
                tangents: Some([1.0, 0.0, 0.0, 1.0]),
                ..Quad::plain()
            },
            r#""scale": 0.5"#,
        ),
        (
            "mirrored",
            Quad {
                mirror_u: true,
                tangents: Some([-1.0, 0.0, 0.0, -1.0]),
                ..Quad::plain()
            },
            r#""scale": 1"#,
        ),
        (
            "transformed",
            Quad::plain(),
            r#""scale": 0.8, "extensions": {"KHR_texture_transform": {"offset": [0.25, 0], "scale": [2, 2]}}"#,
        ),
    ];
    let flat = dir.load(
        "flat.gltf",
        &scene_json(
            &Quad::plain(),
            Quat::IDENTITY,
            r#"{"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.7, 0.6, 1], "metallicFactor": 0, "roughnessFactor": 0.6}}"#,
            "",
            to_light,
        ),
    );
    let unmapped = render(&flat, IntegratorKind::Whitted, 32);
    for (name, quad, info) in cases {
        let material = format!(
            r#"{{"pbrMetallicRoughness": {{"baseColorFactor": [0.8, 0.7, 0.6, 1], "metallicFactor": 0, "roughnessFactor": 0.6}}, "normalTexture": {{"index": 0, {info}}}}}"#
        );
        let json = scene_json(
            &quad,
            Quat::IDENTITY,
            &material,
            &textures(&image),
            to_light,
        );
        let (pixels, _) =
            converts_to_the_same_image(&dir, name, &json, &["normal_map: { image: "], 0.0);
        // The map shows (not a vacuous comparison).
        let changed = pixels
            .iter()
            .zip(&unmapped)
            .filter(|(p, q)| (**p - **q).abs().max_element() > 0.01)
            .count();
        assert!(changed > 100, "{name}: the map changed {changed} pixels");
        // The tangents are in the PLY file (given or computed alike).
        let with_tangents = std::fs::read_dir(dir.0.join(format!("{name}_files")))
            .unwrap()
            .map(|e| std::fs::read(e.unwrap().path()).unwrap())
            .filter(|b| b.windows(17).any(|w| w == b"property float tx"))
            .count();
        assert_eq!(with_tangents, 1, "{name}");
    }
}

/// KHR_texture_transform converts to the texture's `transform:` on base colour, metallic-
/// roughness and emissive textures. The red | green image clamped and shifted by a quarter of
/// u, doubled: the direct and converted renders agree bit for bit, and differ from the render
/// without the transform (so a transform written the wrong way round, its inverse, fails).
/// A rotated transform agrees within rounding.
#[test]
fn convert_writes_texture_transforms_as_native_texture_transforms() {
    let dir = TempDir::new("convert-transform");
    let image = png_uri(2, 1, &[[255, 0, 0, 255], [0, 255, 0, 255]]);
    let extra = format!(
        r#", "textures": [{{"source": 0, "sampler": 0}}], "samplers": [{{"wrapS": 33071, "wrapT": 33071}}], "images": [{{"uri": "{image}"}}]"#
    );
    let material = |transform: &str| {
        let info =
            format!(r#"{{"index": 0, "extensions": {{"KHR_texture_transform": {transform}}}}}"#);
        format!(
            r#"{{"pbrMetallicRoughness": {{"baseColorTexture": {info}, "metallicRoughnessTexture": {info}, "metallicFactor": 0.5, "roughnessFactor": 0.8}}, "emissiveTexture": {info}, "emissiveFactor": [0.1, 0.05, 0]}}"#
        )
    };
    let scene = |transform: &str| {
        scene_json(
            &Quad::plain(),
            Quat::IDENTITY,
            &material(transform),
            &extra,
            Vec3::Z,
        )
    };
    let (plain, text) = converts_to_the_same_image(&dir, "identity", &scene("{}"), &[], 0.0);
    assert!(!text.contains("transform: [ {"), "{text}");
    let (shifted, _) = converts_to_the_same_image(
        &dir,
        "shifted",
        &scene(r#"{"offset": [0.25, 0], "scale": [2, 2]}"#),
        &["transform: [ { matrix: [[0.5, 0, 0, -0.125]"],
        0.0,
    );
    let differing = plain
        .iter()
        .zip(&shifted)
        .filter(|(p, q)| (**p - **q).abs().max_element() > 0.05)
        .count();
    assert!(differing > 100, "the transform changed {differing} pixels");
    // A pure scale is written as a scale.
    converts_to_the_same_image(
        &dir,
        "scaled",
        &scene(r#"{"offset": [0, 0.5], "scale": [0.5, 0.5]}"#),
        &["transform: [ { scale: [2, 2, 1] } ]"],
        0.0,
    );
    converts_to_the_same_image(
        &dir,
        "rotated",
        &scene(r#"{"offset": [0.1, 0.3], "rotation": 0.4, "scale": [1.5, 0.7], "texCoord": 1}"#),
        &["transform: [ { matrix: "],
        1e-4,
    );
}

/// COLOR_0 times a base colour factor other than white, or times a base colour texture, is
/// written as `product: [vertex colours, the factor or texture]`.
#[test]
fn convert_writes_vertex_colours_times_the_base_colour_as_a_product() {
    let dir = TempDir::new("convert-product");
    let colored = Quad {
        colors: Some([
            [1.0, 0.2, 0.2, 1.0],
            [0.2, 1.0, 0.2, 1.0],
            [0.2, 0.2, 1.0, 1.0],
            [1.0, 1.0, 0.2, 1.0],
        ]),
        ..Quad::plain()
    };
    let image = png_uri(2, 1, &[[255, 128, 0, 255], [0, 128, 255, 255]]);
    for (name, pbr, written) in [
        (
            "factor",
            r#""baseColorFactor": [0.5, 0.9, 0.7, 1]"#,
            "color: { product: [{ vertex_colors: {} }, [0.5, 0.9, 0.7]] }",
        ),
        (
            "texture",
            r#""baseColorTexture": {"index": 0}"#,
            "color: { product: [{ vertex_colors: {} }, { image: ",
        ),
    ] {
        let material = format!(
            r#"{{"pbrMetallicRoughness": {{{pbr}, "metallicFactor": 0, "roughnessFactor": 0.7}}}}"#
        );
        let json = scene_json(
            &colored,
            Quat::IDENTITY,
            &material,
            &textures(&image),
            Vec3::new(0.2, 0.3, 1.0),
        );
        converts_to_the_same_image(&dir, name, &json, &[written], 0.0);
    }
}
