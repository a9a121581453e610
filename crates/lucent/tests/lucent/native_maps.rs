//! The native keys `lucent convert` writes for glTF, each on its own with a value known
//! beforehand: a `normal_map` with one texel tilts a lit quad's normal by a known vector, so its
//! brightness follows Lambert's cosine law for the tilted normal (tangents computed from the uvs,
//! given inline, the map's `scale`); a `product` of constant colours is their product; a uv
//! `transform` shifting a clamped red | green image right by half paints the quad red; bad input
//! of each names file:line:column.

use crate::common::TempDir;
use crate::gltf_textures::render;
use glam::Vec3;
use lucent::format::{self, LoadError};
use lucent::transport::IntegratorKind;

const SIZE: u32 = 16;

/// A scene of the quad [-1, 1]² in z = 0 facing +z (uvs u = (x + 1) / 2, v = (y + 1) / 2: dP/du
/// = +x, dP/dv = +y), seen straight on by an orthographic camera, lit by a white directional
/// light travelling along `-to_light`, with `material` (YAML) and `mesh_extra` in its mesh.
fn quad_scene(material: &str, mesh_extra: &str, to_light: Vec3) -> String {
    let d = -to_light.normalize();
    format!(
        "image: {{ width: {SIZE}, height: {SIZE}, background: [0, 0, 0] }}\n\
         camera: {{ position: [0, 0, 5], look_at: [0, 0, 0], up: [0, 1, 0], projection: orthographic, view_width: 2.4 }}\n\
         lights:\n  - directional: {{ direction: [{}, {}, {}], color: [1, 1, 1] }}\n\
         objects:\n  - mesh:\n      vertices: [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]\n      \
         triangles: [[0, 1, 2], [0, 2, 3]]\n      normals: [[0, 0, 1], [0, 0, 1], [0, 0, 1], [0, 0, 1]]\n      \
         uvs: [[0, 0], [1, 0], [1, 1], [0, 1]]\n{mesh_extra}    material: {material}\n",
        d.x, d.y, d.z
    )
}

/// The Whitted pixel at column `x` of the middle row.
fn pixel(dir: &TempDir, text: &str, x: u32) -> Vec3 {
    let loaded = dir.load("scene.yaml", text);
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    let pixels = render(&loaded, IntegratorKind::Whitted, SIZE);
    pixels[((SIZE / 2) * SIZE + x) as usize]
}

fn write_png(dir: &TempDir, name: &str, width: u32, pixels: &[[u8; 3]]) {
    let image = image::RgbImage::from_fn(width, 1, |x, _| image::Rgb(pixels[x as usize]));
    image.save(dir.0.join(name)).unwrap();
}

/// One texel (200, 90, 230) read linear is the tangent-space vector m = 2 rgb / 255 - 1; the
/// shading normal is normalize(m.x s t + m.y s b + m.z n). With the uvs' tangent t = +x (b = +y)
/// the normal is normalize(s m.x, s m.y, m.z); with tangents given as +y (b = n × t = -x) it is
/// normalize(-s m.y, s m.x, m.z). A white Lambert quad's brightness is max(0, normal · l), so the
/// mapped quad over the plain one is (normal · l) / l.z.
#[test]
fn a_normal_map_tilts_the_normal_by_its_texel_in_the_tangent_frame() {
    let dir = TempDir::new("native-normal-map");
    let rgb = [200u8, 90, 230];
    write_png(&dir, "n.png", 1, &[rgb]);
    let m = Vec3::from(rgb.map(|c| 2.0 * c as f32 / 255.0 - 1.0));
    let to_light = Vec3::new(0.6, -0.5, 1.0);
    let l = to_light.normalize();
    let plain = "{ ambient: 0 }";
    let flat = pixel(&dir, &quad_scene(plain, "", to_light), SIZE / 2);
    assert!((flat.x - l.z).abs() < 1e-5, "{flat} vs cos {}", l.z);
    let given = "      tangents: [[0, 1, 0, 1], [0, 1, 0, 1], [0, 1, 0, 1], [0, 1, 0, 1]]\n";
    for (name, scale, extra, normal) in [
        ("computed", 1.0f32, "", Vec3::new(m.x, m.y, m.z)),
        (
            "computed, scale 0.5",
            0.5,
            "",
            Vec3::new(0.5 * m.x, 0.5 * m.y, m.z),
        ),
        ("given", 1.0, given, Vec3::new(-m.y, m.x, m.z)),
    ] {
        let material = format!(
            "{{ ambient: 0, normal_map: {{ image: {{ file: n.png, encoding: linear }}, scale: {scale} }} }}"
        );
        let mapped = pixel(&dir, &quad_scene(&material, extra, to_light), SIZE / 2);
        let expected = normal.normalize().dot(l).max(0.0) / l.z;
        let ratio = mapped.x / flat.x;
        assert!(
            (ratio - expected).abs() < 1e-4,
            "{name}: brightness ratio {ratio}, Lambert says {expected}"
        );
        // Not a vacuous comparison: the tilt changes the brightness by more than 10%.
        assert!((expected - 1.0).abs() > 0.1, "{name}: {expected}");
    }
}

/// `product: [a, b]` multiplies channel by channel, and nests: lit head-on (cos 1), the white
/// quad's colour is the product itself.
#[test]
fn a_product_of_colours_is_their_channel_product() {
    let dir = TempDir::new("native-product");
    let material =
        "{ ambient: 0, color: { product: [[0.5, 1, 0.25], { product: [[0.5, 0.5, 2], [1, 0.8, 1]] }] } }";
    let c = pixel(&dir, &quad_scene(material, "", Vec3::Z), SIZE / 2);
    let expected = Vec3::new(0.25, 0.4, 0.5);
    assert!(
        (c - expected).abs().max_element() < 1e-6,
        "{c} vs {expected}"
    );
}

/// A texture's `transform` places the image in (u, v): `translate: [0.5, 0, 0]` moves the red |
/// green image (4 texels, clamped) right by half the quad, so its red half covers the quad's
/// right half and the clamped red edge its left half: red at u = 0.24 and 0.84, where the image
/// alone shows red and green. (Read the other way round, as the image's own map of (u, v), it
/// would move left and show green at both.)
#[test]
fn a_uv_transform_shifts_the_image_the_way_it_places_it() {
    let dir = TempDir::new("native-uv-transform");
    write_png(
        &dir,
        "rg.png",
        4,
        &[[255, 0, 0], [255, 0, 0], [0, 255, 0], [0, 255, 0]],
    );
    let texture = |transform: &str| {
        format!("{{ ambient: 0, color: {{ image: {{ file: rg.png, wrap: clamp, encoding: linear }}{transform} }} }}")
    };
    let (left, right) = (SIZE / 2 - 4, SIZE / 2 + 4);
    let red = |c: Vec3| c.x > 0.9 && c.y < 0.1;
    let green = |c: Vec3| c.y > 0.9 && c.x < 0.1;
    let plain = quad_scene(&texture(""), "", Vec3::Z);
    assert!(red(pixel(&dir, &plain, left)) && green(pixel(&dir, &plain, right)));
    let shifted = quad_scene(
        &texture(", transform: [{ translate: [0.5, 0, 0] }]"),
        "",
        Vec3::Z,
    );
    for x in [left, right] {
        let c = pixel(&dir, &shifted, x);
        assert!(red(c), "column {x}: {c}");
    }
}

/// Bad `normal_map`, `product` and `tangents` input is reported at its place in the file.
#[test]
fn bad_normal_maps_products_and_tangents_name_their_line_and_column() {
    let dir = TempDir::new("native-maps-errors");
    write_png(&dir, "n.png", 1, &[[128, 128, 255]]);
    let cases = [
        (
            quad_scene(
                "{ normal_map: { image: { file: n.png, projection: planar } } }",
                "",
                Vec3::Z,
            ),
            "a normal map is read at the surface's uv",
        ),
        (
            quad_scene("{ normal_map: { scale: 2 } }", "", Vec3::Z),
            "image",
        ),
        (
            quad_scene(
                "{ normal_map: { image: { file: n.png }, transform: [{ scale: 0 }] } }",
                "",
                Vec3::Z,
            ),
            "degenerate",
        ),
        (
            quad_scene("{ color: { product: [[1, 1, 1]] } }", "", Vec3::Z),
            "`product` takes two colours or textures, got 1",
        ),
        (
            quad_scene(
                "{ diffuse: { product: [[1, 1, 1], [1, 1, 1]] } }",
                "",
                Vec3::Z,
            ),
            "`product` makes colours, not numbers",
        ),
        (
            quad_scene("{}", "      tangents: [[1, 0, 0, 1]]\n", Vec3::Z),
            "1 tangents for 4 vertices",
        ),
    ];
    for (text, wanted) in cases {
        let path = dir.write("bad.yaml", &text);
        match format::load(&path) {
            Err(LoadError::At { location, message }) => {
                assert!(message.contains(wanted), "{message} lacks {wanted}");
                assert!(location.line >= 5, "{message} at line {}", location.line);
                let shown = format::load(&path).err().unwrap().to_string();
                assert!(
                    shown.contains(&format!("bad.yaml:{}:{}", location.line, location.column)),
                    "{shown}"
                );
            }
            other => panic!(
                "expected a located error for {wanted}, got {:?}",
                other.err()
            ),
        }
    }
}
