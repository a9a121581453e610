//! Mitsuba 3 XML scenes: each supported element reads to the scene values its definition gives
//! (Mitsuba's documentation and conventions, worked out by hand below), the Cornell box loads,
//! PLY encodings agree, and errors name file:line:column.

use crate::common::TempDir;
use glam::Vec3;
use lucent::bsdf::model::ConductorModel;
use lucent::bsdf::BsdfModel;
use lucent::format::{self, LoadError, Loaded};
use lucent::light::LightKind;
use lucent::shape::Shape;
use lucent::texture::{ColorSource, ScalarSource};
use lucent::transport::IntegratorKind;
use std::path::Path;

const SENSOR: &str = r#"<sensor type="perspective"><float name="fov" value="45"/>
    <transform name="to_world"><lookat origin="0, 0, 5" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="40"/><integer name="height" value="20"/></film></sensor>"#;

/// Loads `body` inside a scene with a standard sensor, from a file named `name`.
fn load(name: &str, body: &str) -> Result<Loaded, LoadError> {
    let dir = TempDir::new(name);
    let path = dir.write(
        &format!("{name}.xml"),
        format!("<scene version=\"3.0.0\">\n{SENSOR}\n{body}\n</scene>\n"),
    );
    format::load(&path)
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).length() < 1e-5
}

fn model(loaded: &Loaded, shape: usize) -> BsdfModel {
    let m = loaded.scene.shape_material[shape] as usize;
    (*loaded.scene.materials[m].bsdf.clone().unwrap()).clone()
}

#[test]
fn lookat_sensor_gives_position_direction_fov_and_right_handed_image() {
    let loaded = load("camera", "").unwrap();
    let s = &loaded.scene;
    let c = &s.camera;
    assert_eq!(c.position, Vec3::new(0.0, 0.0, 5.0));
    assert!(close(c.forward, Vec3::NEG_Z));
    assert!(close(c.up, Vec3::Y));
    // Looking down -z with y up in right-handed coordinates, +x is on the viewer's right.
    assert!(close(c.right, Vec3::X), "{}", c.right);
    assert!((c.half_width - 22.5f32.to_radians().tan()).abs() < 1e-6);
    assert_eq!((s.width, s.height), (40, 20));
    assert_eq!(s.integrator, IntegratorKind::Path);
    // Mitsuba's defaults: max_depth -1 (unlimited), rr_depth 5.
    assert_eq!((s.max_depth, s.path.rr_depth), (1024, 5));
}

#[test]
fn mirrored_sensor_keeps_mitsubas_image_left_as_plus_x() {
    let body = "";
    let text = format!(
        "<scene version=\"3.0.0\"><sensor type=\"perspective\"><float name=\"fov\" value=\"45\"/><transform name=\"to_world\"><scale x=\"-1\"/></transform></sensor>{body}</scene>"
    );
    let dir = TempDir::new("mirror");
    let loaded = format::load(&dir.write("m.xml", text)).unwrap();
    // to_world's +x (= world -x) is the image's left, so the image right is world +x.
    assert!(close(loaded.scene.camera.right, Vec3::X));
    assert!(close(loaded.scene.camera.forward, Vec3::Z));
}

#[test]
fn integrator_sampler_and_defaults() {
    let text = r#"<scene version="3.0.0"><default name="depth" value="6"/>
        <integrator type="path"><integer name="max_depth" value="$depth"/><integer name="rr_depth" value="3"/></integrator>
        <sensor type="perspective"><float name="fov" value="30"/><sampler type="independent"><integer name="sample_count" value="9"/></sampler></sensor></scene>"#;
    let dir = TempDir::new("integrator");
    let path = dir.write("i.xml", text);
    let s = format::load(&path).unwrap().scene;
    assert_eq!(
        (s.max_depth, s.path.rr_depth, s.samples_per_pixel),
        (6, 3, 9)
    );
    // Mitsuba's film default is 768 x 576.
    assert_eq!((s.width, s.height), (768, 576));
    let s = format::mitsuba::load_with(&path, &[("depth".into(), "2".into())])
        .unwrap()
        .scene;
    assert_eq!(s.max_depth, 2);
}

#[test]
fn rectangle_corners_follow_scale_rotate_translate_in_order() {
    let loaded = load(
        "rectangle",
        r#"<shape type="rectangle"><transform name="to_world"><scale x="2"/><rotate z="1" angle="90"/><translate z="3"/></transform></shape>"#,
    )
    .unwrap();
    let mut corners: Vec<Vec3> = Vec::new();
    for shape in &loaded.scene.shapes {
        let Shape::Triangle(t) = shape else {
            panic!("a rectangle is two triangles")
        };
        corners.extend(t.vertices());
    }
    assert_eq!(loaded.scene.shapes.len(), 2);
    // (±1, ±1, 0) scaled to (±2, ±1, 0), turned 90° about z ((x, y) -> (-y, x)), lifted to z = 3.
    for expected in [
        Vec3::new(-1.0, 2.0, 3.0),
        Vec3::new(1.0, -2.0, 3.0),
        Vec3::new(1.0, 2.0, 3.0),
        Vec3::new(-1.0, -2.0, 3.0),
    ] {
        assert!(
            corners.iter().any(|&c| close(c, expected)),
            "no corner at {expected}: {corners:?}"
        );
    }
    // The normal +z stays +z: both triangles wind counter-clockwise seen from above.
    for shape in &loaded.scene.shapes {
        let Shape::Triangle(t) = shape else {
            unreachable!()
        };
        let [a, b, c] = t.vertices();
        assert!((b - a).cross(c - a).z > 0.0);
    }
    // Mitsuba's default BSDF: one-sided diffuse 0.5.
    let m = &loaded.scene.materials[loaded.scene.shape_material[0] as usize];
    assert!(!m.two_sided);
    assert_eq!(
        model(&loaded, 0),
        BsdfModel::Diffuse {
            reflectance: ColorSource::Constant(Vec3::splat(0.5))
        }
    );
}

#[test]
fn sphere_with_to_world_and_uneven_scale() {
    let loaded = load(
        "sphere",
        r#"<shape type="sphere"><point name="center" x="1" y="0" z="0"/><float name="radius" value="2"/>
           <transform name="to_world"><scale value="3"/><translate z="5"/></transform></shape>
           <shape type="sphere"><transform name="to_world"><scale x="2"/></transform></shape>"#,
    )
    .unwrap();
    let Shape::Sphere(s) = &loaded.scene.shapes[0] else {
        panic!("{:?}", loaded.scene.shapes[0])
    };
    // to_world · translate(center) · scale(radius): centre 3 (1, 0, 0) + (0, 0, 5), radius 6.
    assert!(close(s.center, Vec3::new(3.0, 0.0, 5.0)));
    assert!((s.radius - 6.0).abs() < 1e-5);
    assert!(
        matches!(loaded.scene.shapes[1], Shape::Transformed(_)),
        "an ellipsoid"
    );
}

#[test]
fn conductor_dielectric_plastic_and_twosided_parameters() {
    let loaded = load(
        "bsdfs",
        r#"<shape type="rectangle"><bsdf type="roughconductor"><string name="distribution" value="ggx"/>
             <string name="material" value="Au"/><float name="alpha_u" value="0.1"/><float name="alpha_v" value="0.3"/></bsdf></shape>
           <shape type="rectangle"><bsdf type="dielectric"><string name="int_ior" value="water"/><float name="ext_ior" value="1.25"/></bsdf></shape>
           <shape type="rectangle"><bsdf type="twosided"><bsdf type="roughplastic"><string name="distribution" value="ggx"/>
             <rgb name="diffuse_reflectance" value="0.1, 0.2, 0.3"/><float name="alpha" value="0.05"/><boolean name="nonlinear" value="true"/></bsdf></bsdf></shape>
           <shape type="rectangle"><bsdf type="conductor"><rgb name="eta" value="0.2, 0.9, 1.1"/><rgb name="k" value="3.9, 2.4, 2.1"/></bsdf></shape>"#,
    )
    .unwrap();
    let BsdfModel::Conductor {
        fresnel: ConductorModel::Complex { eta, .. },
        roughness: Some(r),
        ..
    } = model(&loaded, 0)
    else {
        panic!()
    };
    // The preset's values are Mitsuba 3's own (the bsdf tests check them against it).
    let (gold, _) = lucent::bsdf::conductor::preset("Au").unwrap();
    assert!(matches!(eta, ColorSource::Constant(e) if e == gold));
    assert_eq!(
        (r.alpha_u, r.alpha_v),
        (ScalarSource::Constant(0.1), ScalarSource::Constant(0.3))
    );
    // Mitsuba's water is 1.3330; the model holds interior over exterior.
    let BsdfModel::Dielectric {
        ior: ScalarSource::Constant(ior),
        roughness: None,
        ..
    } = model(&loaded, 2)
    else {
        panic!()
    };
    assert!((ior - 1.333 / 1.25).abs() < 1e-6);
    let BsdfModel::Plastic {
        diffuse,
        specular,
        ior: ScalarSource::Constant(ior),
        roughness,
        nonlinear,
    } = model(&loaded, 4)
    else {
        panic!()
    };
    assert_eq!(diffuse, ColorSource::Constant(Vec3::new(0.1, 0.2, 0.3)));
    assert_eq!(specular, ColorSource::Constant(Vec3::ONE));
    // Plastic defaults: polypropylene (1.49) inside, air (1.000277) outside.
    assert!((ior - 1.49 / 1.000277).abs() < 1e-6);
    assert_eq!(roughness, Some(ScalarSource::Constant(0.05)));
    assert!(nonlinear);
    let s = &loaded.scene;
    assert!(s.materials[s.shape_material[4] as usize].two_sided);
    assert!(!s.materials[s.shape_material[0] as usize].two_sided);
    let BsdfModel::Conductor {
        fresnel: ConductorModel::Complex { k, .. },
        roughness: None,
        ..
    } = model(&loaded, 6)
    else {
        panic!()
    };
    assert_eq!(k, ColorSource::Constant(Vec3::new(3.9, 2.4, 2.1)));
}

#[test]
fn refs_area_emitters_point_light_and_constant_environment() {
    let loaded = load(
        "emitters",
        r#"<bsdf type="diffuse" id="grey"><spectrum name="reflectance" value="0.3"/></bsdf>
           <shape type="disk"><ref id="grey"/><emitter type="area"><rgb name="radiance" value="5, 6, 7"/></emitter></shape>
           <shape type="disk"><ref id="grey"/></shape>
           <emitter type="point"><point name="position" x="1" y="2" z="3"/><rgb name="intensity" value="10, 10, 10"/></emitter>
           <emitter type="directional"><vector name="direction" x="0" y="-2" z="0"/><rgb name="irradiance" value="2, 2, 2"/></emitter>
           <emitter type="constant"><rgb name="radiance" value="0.1, 0.2, 0.3"/></emitter>"#,
    )
    .unwrap();
    let s = &loaded.scene;
    let (lit, unlit) = (
        &s.materials[s.shape_material[0] as usize],
        &s.materials[s.shape_material[1] as usize],
    );
    assert_eq!(lit.emission, Vec3::new(5.0, 6.0, 7.0));
    assert_eq!(unlit.emission, Vec3::ZERO);
    assert_eq!(lit.bsdf, unlit.bsdf, "both shapes use the referenced BSDF");
    assert_eq!(
        model(&loaded, 1),
        BsdfModel::Diffuse {
            reflectance: ColorSource::Constant(Vec3::splat(0.3))
        }
    );
    assert_eq!(
        s.lights[0].kind,
        LightKind::Point {
            position: Vec3::new(1.0, 2.0, 3.0),
            inverse_square: true
        }
    );
    assert_eq!(s.lights[0].color, Vec3::splat(10.0));
    assert_eq!(
        s.lights[1].kind,
        LightKind::Directional { to_light: Vec3::Y }
    );
    assert_eq!(s.background, Vec3::new(0.1, 0.2, 0.3));
}

#[test]
fn cornell_box_loads_with_its_shapes_and_one_light() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/cornell-box.xml");
    let s = format::load(&path).unwrap().scene;
    // Six rectangles of two triangles and two cubes of twelve.
    assert_eq!(s.shapes.len(), 6 * 2 + 2 * 12);
    let distinct: std::collections::BTreeSet<u32> = s.shape_id.iter().copied().collect();
    assert_eq!(distinct.len(), 8);
    let emissive: Vec<_> = s
        .materials
        .iter()
        .filter(|m| m.emission != Vec3::ZERO)
        .collect();
    assert_eq!(emissive.len(), 1);
    assert_eq!(emissive[0].emission, Vec3::new(17.0, 12.0, 4.0));
    assert!(s
        .materials
        .iter()
        .filter(|m| m.bsdf.is_some())
        .all(|m| m.two_sided));
    assert_eq!(
        (s.width, s.height, s.samples_per_pixel, s.max_depth),
        (256, 256, 64, 8)
    );
    assert_eq!(s.camera.position, Vec3::new(0.0, 0.0, 3.9));
    // The red wall (x = -1) is on the image's left: the image right is +x.
    assert!(close(s.camera.right, Vec3::X));
}

fn ply_header(format: &str) -> String {
    format!("ply\nformat {format} 1.0\ncomment a unit square and a triangle\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n")
}

const PLY_VERTICES: [[f32; 3]; 5] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [1.0, 1.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.5, 0.5, 1.0],
];
const PLY_FACES: [&[i32]; 2] = [&[0, 1, 2, 3], &[0, 1, 4]];

fn binary_ply(format: &str, big: bool) -> Vec<u8> {
    let mut data = ply_header(format).into_bytes();
    for v in PLY_VERTICES {
        for x in v {
            data.extend(if big {
                x.to_be_bytes()
            } else {
                x.to_le_bytes()
            });
        }
    }
    for f in PLY_FACES {
        data.push(f.len() as u8);
        for &i in f {
            data.extend(if big {
                i.to_be_bytes()
            } else {
                i.to_le_bytes()
            });
        }
    }
    data
}

#[test]
fn ply_ascii_and_both_binary_encodings_give_the_same_triangles() {
    let dir = TempDir::new("ply");
    let mut ascii = ply_header("ascii");
    for v in PLY_VERTICES {
        ascii.push_str(&format!("{} {} {}\n", v[0], v[1], v[2]));
    }
    for f in PLY_FACES {
        let list: Vec<String> = f.iter().map(|i| i.to_string()).collect();
        ascii.push_str(&format!("{} {}\n", f.len(), list.join(" ")));
    }
    let meshes: Vec<_> = [
        dir.write("a.ply", ascii),
        dir.write("l.ply", binary_ply("binary_little_endian", false)),
        dir.write("b.ply", binary_ply("binary_big_endian", true)),
    ]
    .iter()
    .map(|p| format::ply::read_ply(p).unwrap())
    .collect();
    // The quad fans into (0 1 2), (0 2 3); the triangle stays.
    assert_eq!(meshes[0].indices, vec![[0, 1, 2], [0, 2, 3], [0, 1, 4]]);
    assert_eq!(meshes[0].positions[4], Vec3::new(0.5, 0.5, 1.0));
    assert_eq!(meshes[0], meshes[1]);
    assert_eq!(meshes[0], meshes[2]);
    // Through a Mitsuba shape, moved by its to_world.
    dir.write("s.xml", format!("<scene version=\"3.0.0\">{SENSOR}<shape type=\"ply\"><string name=\"filename\" value=\"b.ply\"/><transform name=\"to_world\"><translate x=\"10\"/></transform></shape></scene>"));
    let s = format::load(&dir.0.join("s.xml")).unwrap().scene;
    assert_eq!(s.shapes.len(), 3);
    let Shape::Triangle(t) = &s.shapes[2] else {
        panic!()
    };
    assert!(close(t.vertices()[2], Vec3::new(10.5, 0.5, 1.0)));
}

/// The error text of a scene `body` that must fail.
fn error(name: &str, body: &str) -> String {
    match load(name, body) {
        Ok(_) => panic!("{name}: loaded"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn errors_name_file_line_column_and_what_was_expected() {
    // The body starts on line 4 (after <scene> and the three sensor lines).
    let e = error("unknown_element", "  <volume type=\"grid\"/>");
    assert!(
        e.contains("unknown_element.xml:5:3: <volume type=\"grid\"> is not supported"),
        "{e}"
    );
    let e = error(
        "unknown_bsdf",
        "<shape type=\"sphere\">\n <bsdf type=\"hair\"/></shape>",
    );
    assert!(
        e.contains("unknown_bsdf.xml:6:2: unknown bsdf type 'hair'"),
        "{e}"
    );
    let e = error(
        "beckmann",
        "<shape type=\"sphere\"><bsdf type=\"roughconductor\"/></shape>",
    );
    assert!(
        e.contains("beckmann.xml:5:22:") && e.contains("distribution\" value=\"ggx\""),
        "{e}"
    );
    let e = error(
        "bad_number",
        "<shape type=\"sphere\"><float name=\"radius\" value=\"1.5x\"/></shape>",
    );
    assert!(
        e.contains("bad_number.xml:5:22: expected a number, got '1.5x'"),
        "{e}"
    );
    let e = error(
        "unknown_parameter",
        "<shape type=\"sphere\"><float name=\"radiu\" value=\"1\"/></shape>",
    );
    assert!(
        e.contains("unknown_parameter.xml:5:22: <shape type=\"sphere\"> has no parameter 'radiu'"),
        "{e}"
    );
    let e = error("spectrum", "<shape type=\"sphere\"><bsdf type=\"diffuse\"><spectrum name=\"reflectance\" value=\"400:0.1, 700:0.2\"/></bsdf></shape>");
    assert!(
        e.contains("spectrum.xml:5:43: only a constant <spectrum"),
        "{e}"
    );
    let e = error("integrator", "<integrator type=\"volpath\"/>");
    assert!(
        e.contains("integrator.xml:5:1: unknown integrator type 'volpath'"),
        "{e}"
    );
}

#[test]
fn convert_writes_each_bsdf_with_the_native_keys() {
    let dir = TempDir::new("convert");
    let path = dir.write(
        "c.xml",
        format!(
            r#"<scene version="3.0.0">{SENSOR}
            <shape type="sphere"><bsdf type="roughconductor"><string name="distribution" value="ggx"/><string name="material" value="Cu"/><float name="alpha" value="0.2"/></bsdf></shape>
            <shape type="sphere"><bsdf type="roughdielectric"><string name="distribution" value="ggx"/><float name="int_ior" value="1.5"/><float name="alpha" value="0.3"/></bsdf></shape>
            <shape type="sphere"><bsdf type="thindielectric"/></shape>
            <shape type="disk"><bsdf type="plastic"><float name="int_ior" value="1.6"/></bsdf></shape>
            <emitter type="point"><point name="position" x="1" y="2" z="3"/></emitter></scene>"#
        ),
    );
    let (yaml, _) = format::mitsuba::to_native(&path).unwrap();
    for expected in [
        "camera: { position: [0, 0, 5], look_at: [0, 0, 4], up: [0, 1, 0], fov: 45 }",
        "bsdf: { conductor: { eta: [0.201005, 0.92375, 1.10222], k: [3.91326, 2.45305, 2.14209], tint: [1, 1, 1], alpha: 0.2 } }",
        "bsdf: { dielectric: { ior: 1.5, exterior_ior: 1.000277, alpha: 0.3, reflectance: [1, 1, 1], transmittance: [1, 1, 1] } }",
        "bsdf: { thin_dielectric: { ior: 1.5046, exterior_ior: 1.000277, reflectance: [1, 1, 1], transmittance: [1, 1, 1] } }",
        "bsdf: { plastic: { diffuse: [0.5, 0.5, 0.5], specular: [1, 1, 1], ior: 1.6, exterior_ior: 1.000277, alpha: 0, nonlinear: false } }",
        "two_sided: false",
        "- point: { position: [1, 2, 3], inverse_square: true, color: [1, 1, 1] }",
        "- disc: { center: [0, 0, 0], normal: [0, 0, 1], radius: 1 }",
    ] {
        assert!(yaml.contains(expected), "no '{expected}' in\n{yaml}");
    }
}

/// `convert` writes Mitsuba's textures as native ones (a bitmap with its `to_uv`, a checkerboard
/// at twice the native frequency), and a rectangle and a cube whose BSDF reads the uv (a
/// texture, anisotropic roughness) as their meshes with Mitsuba's uvs: the converted YAML,
/// read back, renders the bits of the XML scene (both build the same shapes and textures) where
/// `to_uv` is a scale by powers of two (its inverse is written exactly); a turned `to_uv` is
/// written as its inverse matrix in shortest decimals and inverted again on reading, which
/// rounds the uv in its last bits: within 1e-4 then.
#[test]
fn converted_textures_render_the_same_image() {
    let dir = TempDir::new("convert-textures");
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/models");
    std::fs::copy(models.join("quadrants.png"), dir.0.join("q.png")).unwrap();
    let scene = |name: &str, to_uv: &str| {
        dir.write(
            name,
            format!(
                r#"<scene version="3.0.0">{SENSOR}
            <shape type="rectangle"><transform name="to_world"><rotate z="1" angle="20"/><scale value="2"/><translate z="-1"/></transform>
              <bsdf type="diffuse"><texture name="reflectance" type="bitmap"><string name="filename" value="q.png"/>
                <transform name="to_uv">{to_uv}</transform></texture></bsdf></shape>
            <shape type="sphere"><point name="center" x="-1.2" y="0" z="0"/><float name="radius" value="0.6"/>
              <bsdf type="diffuse"><texture name="reflectance" type="checkerboard"><rgb name="color0" value="0.9, 0.1, 0.1"/><rgb name="color1" value="0.1, 0.1, 0.9"/></texture></bsdf></shape>
            <shape type="cube"><transform name="to_world"><scale value="0.4"/><rotate y="1" angle="30"/><translate x="1.2"/></transform>
              <bsdf type="roughconductor"><string name="distribution" value="ggx"/><float name="alpha_u" value="0.05"/><float name="alpha_v" value="0.4"/>
                <texture name="specular_reflectance" type="checkerboard"/></bsdf></shape>
            <emitter type="constant"><rgb name="radiance" value="1"/></emitter></scene>"#
            ),
        )
    };
    let render = |path: &Path| {
        let scene = format::load(path).unwrap().scene;
        let settings = lucent::render::Settings {
            spp: 4,
            threads: 2,
            max_depth: 8,
            ..lucent::render::Settings::for_scene(&scene)
        };
        crate::common::build_and_render(&scene, &settings, None)
            .unwrap()
            .0
    };
    let scaled = scene("s.xml", r#"<scale x="2" y="4"/>"#);
    let (yaml, _) = format::mitsuba::to_native(&scaled).unwrap();
    for expected in [
        // Mitsuba's unlimited depth as the native format's largest.
        "max_depth: 1000,",
        "{ image: { file: \"q.png\", wrap: repeat, encoding: srgb }, transform: [ { scale: [0.5, 0.25, 1] } ] }",
        "{ uv_checker: {}, colors: [[0.9, 0.1, 0.1], [0.1, 0.1, 0.9]], transform: [ { scale: [0.5, 0.5, 1] } ] }",
        "tint: { uv_checker: {}, colors: [[0.4, 0.4, 0.4], [0.2, 0.2, 0.2]]",
        "alpha: [0.05, 0.4]",
    ] {
        assert!(yaml.contains(expected), "no '{expected}' in\n{yaml}");
    }
    // The rectangle and the cube are meshes with uvs (4 and 24 vertices), not a polygon or a box.
    assert_eq!(yaml.matches("uvs: [").count(), 2, "{yaml}");
    assert!(
        !yaml.contains("polygon:") && !yaml.contains("box:"),
        "{yaml}"
    );
    let converted = dir.write("s.yaml", yaml);
    let (a, b) = (render(&scaled), render(&converted));
    assert_eq!(a.pixels.len(), 40 * 20);
    // Not a flat image: the textures show.
    let spread = a
        .pixels
        .iter()
        .map(|p| p.x - p.z)
        .fold(0.0f32, |m, d| m.max(d.abs()));
    assert!(spread > 0.3, "{spread}");
    assert_eq!(
        crate::common::pixel_bits(&a.pixels),
        crate::common::pixel_bits(&b.pixels)
    );
    let turned = scene(
        "t.xml",
        r#"<scale x="2" y="3"/><rotate z="1" angle="10"/><translate x="0.25"/>"#,
    );
    let (yaml, _) = format::mitsuba::to_native(&turned).unwrap();
    assert!(
        yaml.contains("encoding: srgb }, transform: [ { matrix: [["),
        "{yaml}"
    );
    let converted = dir.write("t.yaml", yaml);
    let (a, b) = (render(&turned), render(&converted));
    let most = a
        .pixels
        .iter()
        .zip(&b.pixels)
        .map(|(p, q)| (*p - *q).abs().max_element())
        .fold(0.0f32, f32::max);
    assert!(most < 1e-4, "{most}");
    assert!(
        crate::common::pixel_bits(&a.pixels) != crate::common::pixel_bits(&render(&scaled).pixels)
    );
}
