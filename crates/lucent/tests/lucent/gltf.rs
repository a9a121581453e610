//! glTF 2.0 scenes: the example renders, an instanced mesh renders as its copies do, a unit
//! cube's silhouette has the area of its face, GLB and data-URI files read alike, cameras and
//! lights map by the specification's conventions, defaults light and frame a bare model, and
//! errors name the JSON path.

use crate::common::{base64, TempDir};
use crate::common::{build_and_render, count_differing, to_bytes};
use lucent::camera::Projection;
use lucent::format::{self, LoadError, LoadOptions, Loaded};
use lucent::light::LightKind;
use lucent::render::Settings;
use lucent::shape::Shape;
use lucent::transport::IntegratorKind;
use std::path::Path;

/// A unit cube centred on the origin: 8 corners, 12 triangles wound counter-clockwise outside.
fn cube_buffer() -> (Vec<u8>, usize, usize) {
    let mut bytes = Vec::new();
    for i in 0..8 {
        for axis in 0..3 {
            let v: f32 = if i >> axis & 1 == 1 { 0.5 } else { -0.5 };
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    let position_bytes = bytes.len();
    let faces: [[u16; 3]; 12] = [
        [0, 2, 1],
        [1, 2, 3], // -z
        [4, 5, 6],
        [5, 7, 6], // +z
        [0, 1, 4],
        [1, 5, 4], // -y
        [2, 6, 3],
        [3, 6, 7], // +y
        [0, 4, 2],
        [2, 4, 6], // -x
        [1, 3, 5],
        [3, 7, 5], // +x
    ];
    for f in faces {
        for i in f {
            bytes.extend_from_slice(&i.to_le_bytes());
        }
    }
    let index_bytes = bytes.len() - position_bytes;
    (bytes, position_bytes, index_bytes)
}

/// The JSON of a scene of cube meshes: `meshes` meshes sharing the cube's accessors, `nodes`
/// and `extra` top-level members written as given, the buffer as a data URI unless `uri`.
fn cube_scene(meshes: usize, nodes: &str, extra: &str, uri: Option<&str>) -> String {
    let (bytes, positions, indices) = cube_buffer();
    let uri = uri.map_or_else(
        || format!("data:application/octet-stream;base64,{}", base64(&bytes)),
        str::to_string,
    );
    let mesh = r#"{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}"#;
    let meshes = vec![mesh; meshes].join(", ");
    format!(
        r#"{{
  "asset": {{"version": "2.0"}},
  "scene": 0, "scenes": [{{"nodes": [{roots}]}}],
  "nodes": [{nodes}],
  "meshes": [{meshes}],
  "materials": [{{"pbrMetallicRoughness": {{"baseColorFactor": [0.8, 0.8, 0.8, 1], "metallicFactor": 0, "roughnessFactor": 0.5}}}}],
  "buffers": [{{"byteLength": {length}, "uri": "{uri}"}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": {positions}}}, {{"buffer": 0, "byteOffset": {positions}, "byteLength": {indices}}}],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3", "min": [-0.5, -0.5, -0.5], "max": [0.5, 0.5, 0.5]}},
    {{"bufferView": 1, "componentType": 5123, "count": 36, "type": "SCALAR"}}
  ]{extra}
}}"#,
        roots = (0..top_level_objects(nodes))
            .map(|i| i.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        length = bytes.len(),
    )
}

/// How many `{...}` objects a comma-separated list holds at its top level.
fn top_level_objects(list: &str) -> usize {
    let mut depth = 0;
    let mut count = 0;
    for c in list.chars() {
        match c {
            '{' => {
                if depth == 0 {
                    count += 1;
                }
                depth += 1;
            }
            '}' => depth -= 1,
            _ => {}
        }
    }
    count
}

fn load_text(dir: &TempDir, name: &str, json: &str) -> Result<Loaded, LoadError> {
    format::load(&dir.write(name, json))
}

fn render_whitted(loaded: &Loaded) -> Vec<[u8; 3]> {
    let mut scene = loaded.scene.clone();
    scene.integrator = IntegratorKind::Whitted;
    let settings = Settings {
        spp: 1,
        threads: 2,
        integrator: IntegratorKind::Whitted,
        ..Settings::for_scene(&scene)
    };
    let (film, _) = build_and_render(&scene, &settings, None).unwrap();
    to_bytes(&film.pixels)
}

const CAMERA: &str = r#", "cameras": [{"type": "perspective", "perspective": {"yfov": 0.6, "aspectRatio": 1.5, "znear": 0.1}}]"#;

#[test]
fn the_example_scene_loads_without_warnings_and_renders() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/gltf-instancing.gltf");
    let loaded = format::load(&path).unwrap();
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    let scene = &loaded.scene;
    assert_eq!((scene.width, scene.height), (640, 427));
    assert_eq!(scene.integrator, IntegratorKind::Path);
    assert_eq!(scene.lights.len(), 2);
    // The red cube mesh is placed twice: two instances of one group; the rest is flat.
    let instances: Vec<_> = scene
        .shapes
        .iter()
        .filter_map(|s| match s {
            Shape::Transformed(t) => Some(t),
            _ => None,
        })
        .collect();
    assert_eq!(instances.len(), 2);
    match (&instances[0].shape, &instances[1].shape) {
        (Shape::Group(a), Shape::Group(b)) => assert!(std::sync::Arc::ptr_eq(a, b)),
        _ => panic!("instances are not of one group"),
    }
    // 3 cubes of 12 triangles placed once, the floor's 2.
    assert_eq!(scene.shapes.len(), 2 + 2 * 12 + 2);
    let settings = Settings {
        spp: 4,
        threads: 2,
        ..Settings::sized(scene, Some(96), None).unwrap()
    };
    let (film, _) = build_and_render(scene, &settings, None).unwrap();
    assert!(film.pixels.iter().all(|p| p.is_finite()));
    let lit = film
        .pixels
        .iter()
        .filter(|p| p.max_element() > 0.05)
        .count();
    assert!(
        lit > film.pixels.len() / 3,
        "{lit} of {} lit",
        film.pixels.len()
    );
}

/// One mesh placed by two nodes (a shared group, instanced) renders as two meshes placed once
/// each (triangles baked into world space): two different code paths, the same picture.
#[test]
fn an_instanced_mesh_renders_as_its_two_copies() {
    let dir = TempDir::new("instancing");
    let nodes = |second_mesh: usize| {
        format!(
            r#"{{"mesh": 0, "translation": [-0.8, 0, 0], "rotation": [0, 0.3826834, 0, 0.9238795]}},
               {{"mesh": {second_mesh}, "translation": [0.8, 0.3, -0.5], "scale": [0.7, 1.2, 0.7]}},
               {{"camera": 0, "translation": [0, 0.5, 4]}}"#
        )
    };
    let instanced = load_text(
        &dir,
        "instanced.gltf",
        &cube_scene(1, &nodes(0), CAMERA, None),
    )
    .unwrap();
    let copies = load_text(&dir, "copies.gltf", &cube_scene(2, &nodes(1), CAMERA, None)).unwrap();
    assert!(matches!(instanced.scene.shapes[0], Shape::Transformed(_)));
    assert!(matches!(copies.scene.shapes[0], Shape::Triangle(_)));
    let (a, b) = (render_whitted(&instanced), render_whitted(&copies));
    // Rounding differs between the two transforms: a few edge pixels may differ slightly.
    let (differing, _) = count_differing(&a, &b, 2);
    assert!(differing <= a.len() / 500, "{differing} pixels differ");
    let lit = a.iter().filter(|p| p.iter().any(|&c| c > 10)).count();
    assert!(lit > a.len() / 20, "{lit} lit");
}

/// Through an orthographic camera 2 units square, a unit cube seen face on covers a quarter of
/// the image: at 100 × 100 pixels, the 50 × 50 whose centres fall inside the face.
#[test]
fn a_unit_cube_seen_face_on_covers_its_face_area() {
    let dir = TempDir::new("silhouette");
    let nodes = r#"{"mesh": 0}, {"camera": 0, "translation": [0, 0, 5]}"#;
    let camera = r#", "cameras": [{"type": "orthographic", "orthographic": {"xmag": 1, "ymag": 1, "znear": 0.1, "zfar": 10}}]"#;
    let loaded = load_text(&dir, "cube.gltf", &cube_scene(1, nodes, camera, None)).unwrap();
    assert!(matches!(
        loaded.scene.camera.projection,
        Projection::Orthographic { half_width } if half_width == 1.0
    ));
    let mut loaded = loaded;
    loaded.scene.width = 100;
    loaded.scene.height = 100;
    let pixels = render_whitted(&loaded);
    let covered = pixels.iter().filter(|p| p.iter().any(|&c| c > 0)).count();
    assert_eq!(covered, 2500);
}

/// The same scene as a GLB (JSON chunk + BIN chunk) and as JSON with a data URI.
#[test]
fn a_glb_reads_as_the_json_with_a_data_uri_does() {
    let dir = TempDir::new("glb");
    let nodes = r#"{"mesh": 0}"#;
    let json = cube_scene(1, nodes, "", None);
    let (bytes, _, _) = cube_buffer();
    let mut glb_json = cube_scene(1, nodes, "", Some("REMOVE")).replace(r#", "uri": "REMOVE""#, "");
    while !glb_json.len().is_multiple_of(4) {
        glb_json.push(' ');
    }
    let mut bin = bytes.clone();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + glb_json.len() + 8 + bin.len();
    let mut glb = Vec::new();
    glb.extend_from_slice(b"glTF");
    glb.extend_from_slice(&2u32.to_le_bytes());
    glb.extend_from_slice(&(total as u32).to_le_bytes());
    glb.extend_from_slice(&(glb_json.len() as u32).to_le_bytes());
    glb.extend_from_slice(b"JSON");
    glb.extend_from_slice(glb_json.as_bytes());
    glb.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    glb.extend_from_slice(b"BIN\0");
    glb.extend_from_slice(&bin);
    let from_glb = format::load(&dir.write("cube.glb", &glb)).unwrap();
    let from_json = load_text(&dir, "cube.gltf", &json).unwrap();
    assert_eq!(from_glb.scene.shapes.len(), 12);
    assert_eq!(render_whitted(&from_glb), render_whitted(&from_json));
    // An external buffer file beside the glTF reads the same too.
    dir.write("cube data.bin", &bytes);
    let external = load_text(
        &dir,
        "external.gltf",
        &cube_scene(1, nodes, "", Some("cube%20data.bin")),
    )
    .unwrap();
    assert_eq!(render_whitted(&external), render_whitted(&from_json));
}

/// Without a camera the bounds are framed; without lights a headlight is added.
#[test]
fn a_bare_model_is_framed_and_lit() {
    let dir = TempDir::new("bare");
    let loaded = load_text(
        &dir,
        "bare.gltf",
        &cube_scene(1, r#"{"mesh": 0}"#, "", None),
    )
    .unwrap();
    let scene = &loaded.scene;
    assert_eq!((scene.width, scene.height), (640, 480));
    assert_eq!(scene.lights.len(), 1);
    assert!(matches!(
        scene.lights[0].kind,
        LightKind::Point { position, inverse_square: false } if position == scene.camera.position
    ));
    // The camera looks at the cube's centre.
    let to_centre = (-scene.camera.position).normalize();
    assert!(to_centre.dot(scene.camera.forward) > 0.9999);
    let pixels = render_whitted(&loaded);
    let lit = pixels.iter().filter(|p| p.iter().any(|&c| c > 10)).count();
    assert!(lit > pixels.len() / 50, "{lit} lit");
}

#[test]
fn cameras_and_lights_follow_their_nodes() {
    let dir = TempDir::new("lights");
    let nodes = r#"{"mesh": 0},
        {"camera": 0, "translation": [0, 0, 4]},
        {"camera": 1, "translation": [4, 0, 0], "rotation": [0, 0.7071068, 0, 0.7071068]},
        {"translation": [0, 3, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
        {"rotation": [-0.7071068, 0, 0, 0.7071068], "extensions": {"KHR_lights_punctual": {"light": 1}}},
        {"translation": [1, 2, 3], "extensions": {"KHR_lights_punctual": {"light": 2}}}"#;
    let extra = r#", "cameras": [
        {"type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.1}},
        {"type": "perspective", "perspective": {"yfov": 0.9, "aspectRatio": 1, "znear": 0.1}}],
      "extensionsUsed": ["KHR_lights_punctual"],
      "extensions": {"KHR_lights_punctual": {"lights": [
        {"type": "point", "color": [1, 0.5, 0.25], "intensity": 8},
        {"type": "directional", "intensity": 3},
        {"type": "spot", "intensity": 2, "range": 10, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5}}]}}"#;
    let path = dir.write("lights.gltf", cube_scene(1, nodes, extra, None));
    let first = format::load(&path).unwrap();
    let scene = &first.scene;
    assert_eq!(scene.camera.position, glam::Vec3::new(0.0, 0.0, 4.0));
    assert_eq!((scene.width, scene.height), (640, 480));
    // No aspect ratio: 4:3, so tan(horizontal half-angle) = tan(yfov / 2) · 4/3.
    assert!((scene.camera.half_width - 0.25f32.tan() * 4.0 / 3.0).abs() < 1e-6);
    assert!(
        matches!(scene.lights[0].kind, LightKind::Point { position, inverse_square: true } if position == glam::Vec3::new(0.0, 3.0, 0.0))
    );
    assert!((scene.lights[0].color - glam::Vec3::new(8.0, 4.0, 2.0)).length() < 1e-6);
    // -z turned down by -90 degrees about x: the light travels down, toward it is up.
    match &scene.lights[1].kind {
        LightKind::Directional { to_light } => assert!((*to_light - glam::Vec3::Y).length() < 1e-6),
        other => panic!("{other:?}"),
    }
    match &scene.lights[2].kind {
        LightKind::Spot(spot) => {
            assert!((spot.cos_inner - 0.2f32.cos()).abs() < 1e-6);
            assert!((spot.cos_outer - 0.5f32.cos()).abs() < 1e-6);
            assert!((spot.axis + glam::Vec3::Z).length() < 1e-6);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(first.warnings.len(), 1, "{:?}", first.warnings);
    assert!(first.warnings[0].message.contains("lights[2].range"));
    // The second camera: at +x turned to look down -x.
    let second = format::load_with(&path, &LoadOptions { camera: Some(1) }).unwrap();
    assert_eq!((second.scene.width, second.scene.height), (640, 640));
    assert!((second.scene.camera.forward + glam::Vec3::X).length() < 1e-6);
    let error = format::load_with(&path, &LoadOptions { camera: Some(2) })
        .err()
        .unwrap();
    assert!(
        error
            .to_string()
            .contains("camera 2 asked for, the file has 2"),
        "{error}"
    );
}

#[test]
fn errors_name_the_json_path() {
    let dir = TempDir::new("errors");
    let good = cube_scene(1, r#"{"mesh": 0}"#, "", None);
    let cases = [
        // Indices up to 7 where POSITION has 7 vertices.
        (
            good.replace(r#""count": 8"#, r#""count": 7"#),
            "meshes[0].primitives[0].indices",
        ),
        // An accessor longer than its view.
        (
            good.replace(r#""count": 36"#, r#""count": 37"#),
            "accessors[1]",
        ),
        // A missing external buffer.
        (
            cube_scene(1, r#"{"mesh": 0}"#, "", Some("missing.bin")),
            "buffers[0].uri",
        ),
        // An attribute index past the accessors (the gltf crate's validation).
        (
            good.replace(r#""POSITION": 0"#, r#""POSITION": 7"#),
            "meshes[0].primitives[0].attributes",
        ),
        // Indices that are floats.
        (
            good.replace(r#""componentType": 5123"#, r#""componentType": 5126"#),
            "meshes[0].primitives[0].indices",
        ),
    ];
    for (i, (json, expected)) in cases.iter().enumerate() {
        let error = load_text(&dir, &format!("bad{i}.gltf"), json)
            .err()
            .unwrap();
        let text = error.to_string();
        assert!(text.contains(expected), "case {i}: {text}");
        assert!(text.contains(&format!("bad{i}.gltf")), "case {i}: {text}");
    }
}

/// The native format's `metallic_roughness` key reads to the model glTF materials use; ranges
/// are checked where written.
#[test]
fn the_native_metallic_roughness_key_reads_its_values() {
    let text = "camera: { position: [0, -5, 0], look_at: [0, 0, 0], fov: 40 }\n\
image: { width: 8, height: 8, integrator: path }\n\
materials:\n  brass: { bsdf: { metallic_roughness: { base_color: [0.9, 0.7, 0.3], metallic: 0.8, alpha: 0.09, transmission: 0.1, ior: 1.4, opacity: 0.5 } } }\n\
objects:\n  - sphere: { radius: 1 }\n    material: brass\n";
    let loaded =
        format::native::load_text(text, Path::new("mr.yaml")).unwrap_or_else(|e| panic!("{e}"));
    let model = loaded
        .scene
        .materials
        .iter()
        .find_map(|m| m.bsdf.clone())
        .unwrap();
    use lucent::texture::{ColorSource, ScalarSource};
    assert_eq!(
        *model,
        lucent::bsdf::BsdfModel::MetallicRoughness {
            base_color: ColorSource::Constant(glam::Vec3::new(0.9, 0.7, 0.3)),
            metallic: ScalarSource::Constant(0.8),
            alpha: ScalarSource::Constant(0.09),
            transmission: ScalarSource::Constant(0.1),
            ior: 1.4,
            opacity: Some(ScalarSource::Constant(0.5)),
        }
    );
    let bad = text.replace("metallic: 0.8", "metallic: 1.8");
    let error = format::native::load_text(&bad, Path::new("mr.yaml"))
        .err()
        .unwrap()
        .to_string();
    assert!(
        error.contains("mr.yaml:4:") && error.contains("from 0 to 1"),
        "{error}"
    );
}

/// Fuzzed: an image with neither `uri` nor `bufferView` (a mangled key) passed the gltf crate's
/// validation and its `Image::source` unwrapped the missing uri. Now an error naming the image.
#[test]
fn an_image_without_data_is_an_error_not_a_panic() {
    let crash = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fuzz/regressions/gltf/crash-a1d74b1faecffcc98c06c0e0571386f17028eb90"
    ));
    let dir = TempDir::new("gltf-image-without-data");
    let glb = dir.write("crash.glb", std::fs::read(crash).unwrap());
    let message = format::load(&glb).err().expect("an error").to_string();
    assert!(message.contains("images[0]"), "{message}");
    assert!(message.contains("neither uri nor bufferView"), "{message}");
}

/// The cube of corners 0 or 1, stored as 0 or `one` in `component_type` (5126 float, 5122
/// short, 5121 unsigned byte), `normalized` as given, each element padded to 4-byte alignment as
/// glTF asks, placed by a node that centres it.
fn quantized_cube(component_type: u32, normalized: bool, one: f32) -> String {
    let stride = match component_type {
        5126 => 12,
        5122 => 8,
        _ => 4,
    };
    let mut bytes = Vec::new();
    for i in 0..8 {
        let start = bytes.len();
        for axis in 0..3 {
            let v = if i >> axis & 1 == 1 { one } else { 0.0 };
            match component_type {
                5126 => bytes.extend_from_slice(&v.to_le_bytes()),
                5122 => bytes.extend_from_slice(&(v as i16).to_le_bytes()),
                _ => bytes.push(v as u8),
            }
        }
        bytes.resize(start + stride, 0);
    }
    let positions = bytes.len();
    let (_, corner_bytes, _) = cube_buffer();
    let cube = cube_buffer().0;
    bytes.extend_from_slice(&cube[corner_bytes..]);
    let top = one;
    format!(
        r#"{{
  "asset": {{"version": "2.0"}},
  "extensionsUsed": ["KHR_mesh_quantization"], "extensionsRequired": ["KHR_mesh_quantization"],
  "scene": 0, "scenes": [{{"nodes": [0, 1]}}],
  "nodes": [{{"mesh": 0, "translation": [-0.5, -0.5, -0.5]}}, {{"camera": 0, "translation": [0.6, 0.8, 3], "rotation": [-0.13, 0.1, 0, 0.987]}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1, "material": 0}}]}}],
  "materials": [{{"pbrMetallicRoughness": {{"baseColorFactor": [0.8, 0.6, 0.4, 1], "metallicFactor": 0, "roughnessFactor": 0.5}}}}],
  "buffers": [{{"byteLength": {length}, "uri": "data:application/octet-stream;base64,{data}"}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": {positions}, "byteStride": {stride}, "target": 34962}}, {{"buffer": 0, "byteOffset": {positions}, "byteLength": 72}}],
  "accessors": [
    {{"bufferView": 0, "componentType": {component_type}, "normalized": {normalized}, "count": 8, "type": "VEC3", "min": [0, 0, 0], "max": [{top}, {top}, {top}]}},
    {{"bufferView": 1, "componentType": 5123, "count": 36, "type": "SCALAR"}}
  ],
  "cameras": [{{"type": "perspective", "perspective": {{"yfov": 0.7, "znear": 0.1}}}}]
}}"#,
        length = bytes.len(),
        data = base64(&bytes),
    )
}

/// KHR_mesh_quantization: integer positions, raw or normalised, read to the same floats as the float cube, so the images are identical; the
/// extension may be required.
#[test]
fn quantized_positions_render_as_the_float_mesh() {
    let dir = TempDir::new("gltf-quantized");
    let reference = load_text(&dir, "float.gltf", &quantized_cube(5126, false, 1.0)).unwrap();
    let want = render_whitted(&reference);
    assert!(
        want.iter().any(|p| p[0] > 0 && p != &want[0]),
        "the cube is in view"
    );
    // Raw shorts and bytes of 1 and normalised shorts of 32767 and bytes of 255 all read as 1.
    for (component_type, normalized, one) in [
        (5122, false, 1.0),
        (5121, false, 1.0),
        (5122, true, 32767.0),
        (5121, true, 255.0),
    ] {
        let json = quantized_cube(component_type, normalized, one);
        let loaded = load_text(&dir, "quantized.gltf", &json).unwrap();
        assert_eq!(
            count_differing(&render_whitted(&loaded), &want, 0).0,
            0,
            "componentType {component_type}, normalized {normalized}"
        );
    }
}
