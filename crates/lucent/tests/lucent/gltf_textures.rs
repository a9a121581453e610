//! glTF textures beyond the base colour: a tangent-space normal map shades a flat quad as the
//! quad tilted to the mapped normal is shaded (given and computed tangents, mirrored uvs, flat
//! primitives, `scale`), in both integrators; COLOR_0 multiplies the base colour; sampler wrap
//! modes per axis, KHR_texture_transform and TEXCOORD_1; MASK cut-outs pass filtered shadows.

use crate::common::build_and_render;
use crate::common::{base64, TempDir};
use glam::{Quat, Vec3};
use lucent::format::{self, Loaded};
use lucent::render::Settings;
use lucent::transport::IntegratorKind;

/// A PNG of `width` × `height` RGBA pixels (rows from the top) as a data URI.
pub(crate) fn png_uri(width: u32, height: u32, pixels: &[[u8; 4]]) -> String {
    let image = image::RgbaImage::from_fn(width, height, |x, y| {
        image::Rgba(pixels[(y * width + x) as usize])
    });
    let mut bytes = Vec::new();
    image
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .unwrap();
    format!("data:image/png;base64,{}", base64(&bytes))
}

fn floats(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// The quad [-1, 1]² in z = 0 facing +z, wound counter-clockwise, with glTF uvs upright on it
/// (u = (x + 1) / 2, v = (1 - y) / 2: the image's top row at y = 1), u mirrored when
/// `mirror_u`.
pub(crate) struct Quad {
    pub(crate) mirror_u: bool,
    pub(crate) normals: bool,
    pub(crate) tangents: Option<[f32; 4]>,
    pub(crate) colors: Option<[[f32; 4]; 4]>,
}

impl Quad {
    pub(crate) fn plain() -> Quad {
        Quad {
            mirror_u: false,
            normals: true,
            tangents: None,
            colors: None,
        }
    }

    /// The buffer, its views and accessors (JSON) and the attributes object.
    pub(crate) fn data(&self) -> (Vec<u8>, String, String, String) {
        let corners = [(-1.0f32, -1.0f32), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
        let mut bytes = Vec::new();
        let mut views = Vec::new();
        let mut accessors = Vec::new();
        let mut attributes = Vec::new();
        let mut add = |name: &str, data: Vec<u8>, kind: &str, count: usize, extra: &str| {
            views.push(format!(
                r#"{{"buffer": 0, "byteOffset": {}, "byteLength": {}}}"#,
                bytes.len(),
                data.len()
            ));
            accessors.push(format!(
                r#"{{"bufferView": {}, "componentType": 5126, "count": {count}, "type": "{kind}"{extra}}}"#,
                views.len() - 1
            ));
            if !name.is_empty() {
                attributes.push(format!(r#""{name}": {}"#, accessors.len() - 1));
            }
            bytes.extend(data);
        };
        let positions: Vec<f32> = corners.iter().flat_map(|&(x, y)| [x, y, 0.0]).collect();
        add(
            "POSITION",
            floats(&positions),
            "VEC3",
            4,
            r#", "min": [-1, -1, 0], "max": [1, 1, 0]"#,
        );
        if self.normals {
            add("NORMAL", floats(&[0.0, 0.0, 1.0].repeat(4)), "VEC3", 4, "");
        }
        let uvs: Vec<f32> = corners
            .iter()
            .flat_map(|&(x, y)| {
                let u = (x + 1.0) / 2.0;
                [if self.mirror_u { 1.0 - u } else { u }, (1.0 - y) / 2.0]
            })
            .collect();
        add("TEXCOORD_0", floats(&uvs), "VEC2", 4, "");
        // A second set: the first scaled by 2 about the image's corner.
        let doubled: Vec<f32> = uvs.iter().map(|t| 2.0 * t).collect();
        add("TEXCOORD_1", floats(&doubled), "VEC2", 4, "");
        if let Some(t) = self.tangents {
            add("TANGENT", floats(&t.repeat(4)), "VEC4", 4, "");
        }
        if let Some(c) = self.colors {
            add("COLOR_0", floats(c.as_flattened()), "VEC4", 4, "");
        }
        let indices: Vec<u8> = [0u16, 1, 2, 0, 2, 3]
            .iter()
            .flat_map(|i| i.to_le_bytes())
            .collect();
        views.push(format!(
            r#"{{"buffer": 0, "byteOffset": {}, "byteLength": 12}}"#,
            bytes.len()
        ));
        accessors.push(format!(
            r#"{{"bufferView": {}, "componentType": 5123, "count": 6, "type": "SCALAR"}}"#,
            views.len() - 1
        ));
        bytes.extend(indices);
        (
            bytes,
            views.join(", "),
            accessors.join(", "),
            attributes.join(", "),
        )
    }
}

/// `q` as glTF's [x, y, z, w].
pub(crate) fn quaternion(q: Quat) -> String {
    format!("[{}, {}, {}, {}]", q.x, q.y, q.z, q.w)
}

/// A scene of the quad under `rotation`, with `material` (JSON), `textures` and `images`
/// members (JSON, may be empty), an orthographic camera on +z looking down -z and a
/// directional light from `to_light`.
pub(crate) fn scene_json(
    quad: &Quad,
    rotation: Quat,
    material: &str,
    extra: &str,
    to_light: Vec3,
) -> String {
    let (bytes, views, accessors, attributes) = quad.data();
    let light = Quat::from_rotation_arc(Vec3::Z, to_light.normalize());
    let count = accessors.matches("bufferView").count();
    format!(
        r#"{{
  "asset": {{"version": "2.0"}},
  "extensionsUsed": ["KHR_lights_punctual", "KHR_texture_transform"],
  "scene": 0, "scenes": [{{"nodes": [0, 1, 2]}}],
  "nodes": [
    {{"mesh": 0, "rotation": {rotation}}},
    {{"camera": 0, "translation": [0, 0, 5]}},
    {{"rotation": {light}, "extensions": {{"KHR_lights_punctual": {{"light": 0}}}}}}
  ],
  "meshes": [{{"primitives": [{{"attributes": {{{attributes}}}, "indices": {indices}, "material": 0}}]}}],
  "materials": [{material}],
  "cameras": [{{"type": "orthographic", "orthographic": {{"xmag": 1.2, "ymag": 1.2, "znear": 0.1, "zfar": 10}}}}],
  "extensions": {{"KHR_lights_punctual": {{"lights": [{{"type": "directional", "intensity": 2}}]}}}},
  "buffers": [{{"byteLength": {length}, "uri": "data:application/octet-stream;base64,{data}"}}],
  "bufferViews": [{views}],
  "accessors": [{accessors}]{extra}
}}"#,
        rotation = quaternion(rotation),
        light = quaternion(light),
        indices = count - 1,
        length = bytes.len(),
        data = base64(&bytes),
    )
}

/// The linear pixels of a `size` × `size` render with one sample per pixel.
pub(crate) fn render(loaded: &Loaded, integrator: IntegratorKind, size: u32) -> Vec<Vec3> {
    let mut scene = loaded.scene.clone();
    scene.width = size;
    scene.height = size;
    scene.integrator = integrator;
    let settings = Settings {
        spp: 1,
        threads: 2,
        integrator,
        ..Settings::for_scene(&scene)
    };
    build_and_render(&scene, &settings, None).unwrap().0.pixels
}

/// The pixels of the central `n` × `n` block of a `size`-wide image.
pub(crate) fn centre(pixels: &[Vec3], size: usize, n: usize) -> Vec<Vec3> {
    let start = (size - n) / 2;
    (start..start + n)
        .flat_map(|y| (start..start + n).map(move |x| pixels[y * size + x]))
        .collect()
}

const PBR: &str = r#""pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.7, 0.6, 1], "metallicFactor": 0, "roughnessFactor": 0.6}"#;

/// The normal a constant texel `rgb` maps to on the quad (tangent-space x along dP/du, y along
/// dP/dv, which on the upright quad are +x and +y; u mirrored makes dP/du = -x), as glTF's
/// specification computes it: normalize((2 rgb / 255 - 1) (scale, scale, 1)).
fn mapped_normal(rgb: [u8; 3], scale: f32, mirror_u: bool) -> Vec3 {
    let [x, y, z] = rgb.map(|c| 2.0 * c as f32 / 255.0 - 1.0);
    let x = if mirror_u { -x } else { x };
    Vec3::new(x * scale, y * scale, z).normalize()
}

/// A normal-mapped flat quad is lit as the quad turned to face the mapped normal: same view,
/// same light, same normal, so the same shading, pixel for pixel (the tilted quad is a
/// different surface, so the comparison checks the map, the tangent frame and its handedness
/// against geometry). Green tilts toward the image's top (glTF's "+Y up").
#[test]
fn a_normal_map_shades_like_the_surface_tilted_to_its_normal() {
    let dir = TempDir::new("normal-map");
    let rgb = [200u8, 90, 230];
    let texel = png_uri(1, 1, &[[rgb[0], rgb[1], rgb[2], 255]]);
    let images = format!(r#", "textures": [{{"source": 0}}], "images": [{{"uri": "{texel}"}}]"#);
    let to_light = Vec3::new(0.4, 0.35, 1.0);
    let size = 24;
    let cases: [(&str, Quad, f32); 6] = [
        ("computed tangents", Quad::plain(), 1.0),
        (
            "given tangents",
            Quad {
                tangents: Some([1.0, 0.0, 0.0, 1.0]),
                ..Quad::plain()
            },
            1.0,
        ),
        (
            "mirrored u, computed",
            Quad {
                mirror_u: true,
                ..Quad::plain()
            },
            1.0,
        ),
        (
            "mirrored u, given w = -1",
            Quad {
                mirror_u: true,
                tangents: Some([-1.0, 0.0, 0.0, -1.0]),
                ..Quad::plain()
            },
            1.0,
        ),
        (
            "flat primitive",
            Quad {
                normals: false,
                ..Quad::plain()
            },
            1.0,
        ),
        ("scale 0.5", Quad::plain(), 0.5),
    ];
    for (name, quad, scale) in cases {
        let material = format!(r#"{{{PBR}, "normalTexture": {{"index": 0, "scale": {scale}}}}}"#);
        let mapped = dir.load(
            "mapped.gltf",
            &scene_json(&quad, Quat::IDENTITY, &material, &images, to_light),
        );
        assert!(mapped.warnings.is_empty(), "{name}: {:?}", mapped.warnings);
        let normal = mapped_normal(rgb, scale, quad.mirror_u);
        let tilt = Quat::from_rotation_arc(Vec3::Z, normal);
        let reference = Quad {
            tangents: None,
            ..quad
        };
        let tilted = dir.load(
            "tilted.gltf",
            &scene_json(&reference, tilt, &format!("{{{PBR}}}"), "", to_light),
        );
        let flat = dir.load(
            "flat.gltf",
            &scene_json(
                &reference,
                Quat::IDENTITY,
                &format!("{{{PBR}}}"),
                "",
                to_light,
            ),
        );
        for integrator in [IntegratorKind::Whitted, IntegratorKind::Path] {
            let a = centre(&render(&mapped, integrator, size), size as usize, 8);
            let b = centre(&render(&tilted, integrator, size), size as usize, 8);
            let c = centre(&render(&flat, integrator, size), size as usize, 8);
            for ((p, q), r) in a.iter().zip(&b).zip(&c) {
                assert!(
                    (*p - *q).abs().max_element() <= 1e-4 * q.max_element().max(1.0),
                    "{name}, {integrator:?}: mapped {p} vs tilted {q}"
                );
                assert!(p.max_element() > 0.01, "{name}: black");
                // The map changes the shading (not a vacuous comparison).
                assert!(
                    (*p - *r).abs().max_element() > 0.005,
                    "{name}, {integrator:?}: the map did nothing ({p} vs {r})"
                );
            }
        }
    }
}

/// COLOR_0 multiplies the base colour factor: the product as a factor renders the same.
#[test]
fn vertex_colours_multiply_the_base_colour() {
    let dir = TempDir::new("colors");
    let color = [0.6f32, 0.4, 0.9, 1.0];
    let colored = Quad {
        colors: Some([color; 4]),
        ..Quad::plain()
    };
    let material = |factor: [f32; 3]| {
        format!(
            r#"{{"pbrMetallicRoughness": {{"baseColorFactor": [{}, {}, {}, 1], "metallicFactor": 0, "roughnessFactor": 0.7}}}}"#,
            factor[0], factor[1], factor[2]
        )
    };
    let to_light = Vec3::new(0.2, 0.3, 1.0);
    let a = dir.load(
        "colored.gltf",
        &scene_json(
            &colored,
            Quat::IDENTITY,
            &material([0.5, 1.0, 0.8]),
            "",
            to_light,
        ),
    );
    let product = [0.5 * 0.6, 0.4, 0.8 * 0.9];
    let b = dir.load(
        "product.gltf",
        &scene_json(
            &Quad::plain(),
            Quat::IDENTITY,
            &material(product),
            "",
            to_light,
        ),
    );
    for integrator in [IntegratorKind::Whitted, IntegratorKind::Path] {
        let (p, q) = (render(&a, integrator, 16), render(&b, integrator, 16));
        let lit = p.iter().filter(|c| c.max_element() > 0.01).count();
        assert!(lit > 100, "{lit}");
        for (x, y) in p.iter().zip(&q) {
            assert!(
                (*x - *y).abs().max_element() <= 1e-5,
                "{integrator:?}: {x} vs {y}"
            );
        }
    }
}

/// A 2 × 1 image, red | green, on the quad read at TEXCOORD_1 (twice TEXCOORD_0): u runs over
/// two copies. REPEAT shows red green red green across the quad, MIRRORED_REPEAT red green
/// green red; KHR_texture_transform's scale 2 on TEXCOORD_0 is the same as TEXCOORD_1.
#[test]
fn wrap_modes_texture_transforms_and_the_second_uv_set() {
    let dir = TempDir::new("wrap");
    let image = png_uri(2, 1, &[[255, 0, 0, 255], [0, 255, 0, 255]]);
    let textured = |wrap_s: u32, info: &str| {
        let material = format!(
            r#"{{"pbrMetallicRoughness": {{"baseColorTexture": {info}, "metallicFactor": 0, "roughnessFactor": 1}}}}"#
        );
        let extra = format!(
            r#", "textures": [{{"source": 0, "sampler": 0}}], "samplers": [{{"wrapS": {wrap_s}, "wrapT": 33071}}], "images": [{{"uri": "{image}"}}]"#
        );
        dir.load(
            "wrap.gltf",
            &scene_json(&Quad::plain(), Quat::IDENTITY, &material, &extra, Vec3::Z),
        )
    };
    let size = 32usize;
    // The quad spans pixels 3.2 to 28.8 (xmag 1.2): sample columns inside each quarter.
    let column = |pixels: &[Vec3], x: usize| pixels[(size / 2) * size + x];
    let redder = |c: Vec3| c.x > 2.0 * c.y;
    let greener = |c: Vec3| c.y > 2.0 * c.x;
    for (wrap, expected) in [
        (10497u32, [true, false, true, false]),
        (33648, [true, false, false, true]),
    ] {
        let loaded = textured(wrap, r#"{"index": 0, "texCoord": 1}"#);
        assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
        let pixels = render(&loaded, IntegratorKind::Whitted, size as u32);
        // Quarter centres at u0 = 1/16, 7/16, 9/16, 15/16 of the quad: the first texel of a
        // copy or the second, away from the blends between texel centres.
        for (quarter, red) in [5usize, 13, 18, 26].into_iter().zip(expected) {
            let c = column(&pixels, quarter);
            assert!(
                if red { redder(c) } else { greener(c) },
                "wrapS {wrap}, column {quarter}: {c}"
            );
        }
        let transformed = textured(
            wrap,
            r#"{"index": 0, "extensions": {"KHR_texture_transform": {"scale": [2, 2]}}}"#,
        );
        let same = render(&transformed, IntegratorKind::Whitted, size as u32);
        for (a, b) in pixels.iter().zip(&same) {
            assert!((*a - *b).abs().max_element() <= 1e-4, "{a} vs {b}");
        }
    }
    // Textures of one material on different sets: the first's is used, with a warning that
    // names the JSON path (and no line).
    let material = r#"{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicRoughnessTexture": {"index": 0, "texCoord": 1}}}"#;
    let extra = format!(r#", "textures": [{{"source": 0}}], "images": [{{"uri": "{image}"}}]"#);
    let loaded = dir.load(
        "sets.gltf",
        &scene_json(&Quad::plain(), Quat::IDENTITY, material, &extra, Vec3::Z),
    );
    let text = loaded
        .warnings
        .iter()
        .map(|w| w.to_string())
        .collect::<Vec<_>>();
    assert_eq!(text.len(), 1, "{text:?}");
    assert!(
        text[0].contains("sets.gltf: warning: materials[0].pbrMetallicRoughness.metallicRoughnessTexture: reads TEXCOORD_1"),
        "{text:?}"
    );
}

/// `lucent convert` writes glTF's mirrored and per-axis wraps as the native `wrap:` (one mode,
/// or `[u's, v's]`), and the converted scene renders what the glTF renders: the red | green
/// image over two copies of u (TEXCOORD_1) shows red green green red under MIRRORED_REPEAT,
/// which the native scene must reproduce pixel for pixel.
#[test]
fn convert_writes_mirrored_and_per_axis_wraps_as_native_wraps() {
    let dir = TempDir::new("wrap-convert");
    let image = png_uri(2, 1, &[[255, 0, 0, 255], [0, 255, 0, 255]]);
    for (wrap_s, wrap_t, written) in [
        (33648u32, 33648u32, "wrap: mirror"),
        (33648, 33071, "wrap: [mirror, clamp]"),
        (10497, 33648, "wrap: [repeat, mirror]"),
    ] {
        let material = r#"{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0, "texCoord": 1}, "metallicFactor": 0, "roughnessFactor": 1}}"#;
        let extra = format!(
            r#", "textures": [{{"source": 0, "sampler": 0}}], "samplers": [{{"wrapS": {wrap_s}, "wrapT": {wrap_t}}}], "images": [{{"uri": "{image}"}}]"#
        );
        let gltf = dir.write(
            &format!("wrap-{wrap_s}-{wrap_t}.gltf"),
            scene_json(&Quad::plain(), Quat::IDENTITY, material, &extra, Vec3::Z),
        );
        let yaml = dir.0.join(format!("wrap-{wrap_s}-{wrap_t}.yaml"));
        lucent::format::gltf::convert::convert(&gltf, &yaml).unwrap();
        let text = std::fs::read_to_string(&yaml).unwrap();
        assert!(text.contains(written), "{written} not in {text}");
        let native = format::load(&yaml).unwrap();
        let direct = format::load(&gltf).unwrap();
        for integrator in [IntegratorKind::Whitted, IntegratorKind::Path] {
            let a = render(&direct, integrator, 32);
            let b = render(&native, integrator, 32);
            assert_eq!(a, b, "{written}, {integrator:?}");
        }
    }
    // The native key's errors name what it takes.
    let bad = dir.write(
        "bad.yaml",
        "camera: { position: [0, 0, 5], look_at: [0, 0, 0], up: [0, 1, 0], fov: 40 }\nobjects:\n  - sphere: { center: [0, 0, 0], radius: 1, material: { color: { image: { file: x.png, wrap: [mirror] } } } }\n",
    );
    let message = format::load(&bad).err().unwrap().to_string();
    assert!(message.contains("bad.yaml:"), "{message}");
}

/// A MASK material cut away entirely (alpha 0 under the cutoff) over a floor, the light from
/// straight above: in Whitted mode the floor under it is lit as if it were not there (filtered
/// shadow rays pass its holes untinted, eye rays see through), while the same leaf with alpha
/// 1 shadows it.
#[test]
fn a_masked_out_surface_casts_no_whitted_shadow() {
    let dir = TempDir::new("mask");
    let (bytes, views, accessors, attributes) = Quad::plain().data();
    let count = accessors.matches("bufferView").count();
    let scene = |alpha: u8, leaf: bool| {
        let image = png_uri(1, 1, &[[40, 200, 40, alpha]]);
        let leaf_node = if leaf {
            r#", {"mesh": 1, "translation": [0, 0, 0.5], "scale": [0.5, 0.5, 0.5]}"#
        } else {
            ""
        };
        format!(
            r#"{{
  "asset": {{"version": "2.0"}},
  "extensionsUsed": ["KHR_lights_punctual"],
  "scene": 0, "scenes": [{{"nodes": [0, 1, 2{more}]}}],
  "nodes": [
    {{"mesh": 0}},
    {{"camera": 0, "translation": [0, 0, 5]}},
    {{"extensions": {{"KHR_lights_punctual": {{"light": 0}}}}}}{leaf_node}
  ],
  "meshes": [
    {{"primitives": [{{"attributes": {{{attributes}}}, "indices": {indices}, "material": 0}}]}},
    {{"primitives": [{{"attributes": {{{attributes}}}, "indices": {indices}, "material": 1}}]}}
  ],
  "materials": [
    {{{PBR}}},
    {{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 0}}, "metallicFactor": 0}}, "alphaMode": "MASK", "doubleSided": true}}
  ],
  "textures": [{{"source": 0}}], "images": [{{"uri": "{image}"}}],
  "cameras": [{{"type": "orthographic", "orthographic": {{"xmag": 1.2, "ymag": 1.2, "znear": 0.1, "zfar": 10}}}}],
  "extensions": {{"KHR_lights_punctual": {{"lights": [{{"type": "directional", "intensity": 2}}]}}}},
  "buffers": [{{"byteLength": {length}, "uri": "data:application/octet-stream;base64,{data}"}}],
  "bufferViews": [{views}],
  "accessors": [{accessors}]
}}"#,
            more = if leaf { ", 3" } else { "" },
            indices = count - 1,
            length = bytes.len(),
            data = base64(&bytes),
        )
    };
    let size = 24usize;
    let image = |alpha: u8, leaf: bool| {
        let loaded = dir.load("mask.gltf", &scene(alpha, leaf));
        centre(
            &render(&loaded, IntegratorKind::Whitted, size as u32),
            size,
            6,
        )
    };
    let bare = image(0, false);
    let cut = image(0, true);
    let solid = image(255, true);
    for ((b, c), s) in bare.iter().zip(&cut).zip(&solid) {
        assert!((*b - *c).abs().max_element() <= 1e-5, "{b} vs {c}");
        assert!(b.max_element() > 0.05);
        // The solid leaf hides the floor: its own green colour, not the floor's.
        assert!(s.y > 1.5 * s.x, "{s}");
    }
}

/// An emissive mesh placed by two nodes is copied into each (top-level triangles, which the
/// path tracer samples as lights), not instanced.
#[test]
fn an_emissive_mesh_placed_twice_is_copied_not_instanced() {
    let dir = TempDir::new("emissive");
    let (bytes, views, accessors, attributes) = Quad::plain().data();
    let count = accessors.matches("bufferView").count();
    let json = format!(
        r#"{{
  "asset": {{"version": "2.0"}},
  "scenes": [{{"nodes": [0, 1]}}],
  "nodes": [{{"mesh": 0}}, {{"mesh": 0, "translation": [3, 0, 0]}}],
  "meshes": [{{"primitives": [{{"attributes": {{{attributes}}}, "indices": {indices}, "material": 0}}]}}],
  "materials": [{{"emissiveFactor": [1, 0.5, 0.2]}}],
  "buffers": [{{"byteLength": {length}, "uri": "data:application/octet-stream;base64,{data}"}}],
  "bufferViews": [{views}],
  "accessors": [{accessors}]
}}"#,
        indices = count - 1,
        length = bytes.len(),
        data = base64(&bytes),
    );
    let loaded = dir.load("glow.gltf", &json);
    let shapes = &loaded.scene.shapes;
    assert_eq!(shapes.len(), 4);
    assert!(shapes
        .iter()
        .all(|s| matches!(s, lucent::shape::Shape::Triangle(_))));
    // Lit by its own glow: no headlight added.
    assert!(loaded.scene.lights.is_empty());
}

/// The normal-map example loads without warnings, renders lit and finite, and its maps change
/// the picture (the same scene without them differs).
#[test]
fn the_normal_map_example_renders_and_its_maps_show() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/gltf-normal-map.gltf");
    let loaded = format::load(&path).unwrap();
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    let mapped = loaded
        .scene
        .materials
        .iter()
        .filter(|m| m.textures.as_ref().is_some_and(|t| t.normal_map.is_some()))
        .count();
    assert_eq!(mapped, 2);
    let mut flat = Loaded {
        scene: loaded.scene.clone(),
        warnings: Vec::new(),
    };
    for m in &mut flat.scene.materials {
        if let Some(t) = &m.textures {
            let mut t = (**t).clone();
            t.normal_map = None;
            m.textures = Some(std::sync::Arc::new(t));
        }
    }
    let a = render(&loaded, IntegratorKind::Path, 48);
    let b = render(&flat, IntegratorKind::Path, 48);
    assert!(a.iter().all(|p| p.is_finite()));
    let lit = a.iter().filter(|p| p.max_element() > 0.05).count();
    assert!(lit > a.len() / 3, "{lit} of {} lit", a.len());
    let differing = a
        .iter()
        .zip(&b)
        .filter(|(p, q)| (**p - **q).abs().max_element() > 0.02)
        .count();
    assert!(differing > a.len() / 20, "{differing} pixels differ");
}
