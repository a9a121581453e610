//! The native format's path-tracing keys: a material's `bsdf` read into the BsdfModel the path
//! tracer samples (each kind, presets, anisotropic roughness, index ratios, textures), the Whitted
//! look a `bsdf` gives Whitted renders, the image's integrator keys, and errors at
//! file:line:column for bad values.

use lucent::bsdf::model::{ConductorModel, Roughness};
use lucent::bsdf::BsdfModel;
use lucent::format::{self, native, LoadError};
use lucent::material::{Fresnel, Highlight, Material};
use lucent::texture::{ColorSource, ScalarSource};
use lucent::transport::{IntegratorKind, PathOptions};
use lucent::Vec3;
use std::path::{Path, PathBuf};

const CAMERA: &str = "camera: { position: [0, -5, 0], look_at: [0, 0, 0] }\n";

fn load(text: &str) -> Result<format::Loaded, LoadError> {
    native::load_text(text, Path::new("test.yaml"))
}

/// The material of the one sphere of a scene whose material is `material` (written in place).
fn material(material: &str) -> Material {
    let scene = load(&format!(
        "{CAMERA}objects:\n  - sphere: {{ radius: 1 }}\n    material: {material}\n"
    ))
    .unwrap_or_else(|e| panic!("{e}"))
    .scene;
    scene.materials[scene.shape_material[0] as usize].clone()
}

fn model(text: &str) -> BsdfModel {
    let m = material(&format!("{{ bsdf: {text} }}"));
    (*m.bsdf.expect("the material has a bsdf")).clone()
}

fn constant(c: [f32; 3]) -> ColorSource {
    ColorSource::Constant(Vec3::from_array(c))
}

/// The error's line, column and message; panics if the text loads.
fn error(text: &str) -> (usize, usize, String) {
    match load(text) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(LoadError::At { location, message }) => (location.line, location.column, message),
        Err(e) => panic!("expected a located error, got {e}"),
    }
}

/// ((η − 1)² + k²) / ((η + 1)² + k²), written out per channel.
fn normal_reflectance(eta: f32, k: f32) -> f32 {
    ((eta - 1.0).powi(2) + k * k) / ((eta + 1.0).powi(2) + k * k)
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() < 1e-5
}

#[test]
fn a_material_without_bsdf_has_none() {
    assert!(material("{ color: [1, 0, 0] }").bsdf.is_none());
}

#[test]
fn diffuse_reads_its_reflectance_and_defaults_to_half_grey() {
    assert_eq!(
        model("{ diffuse: { reflectance: [0.2, 0.4, 0.6] } }"),
        BsdfModel::Diffuse {
            reflectance: constant([0.2, 0.4, 0.6])
        }
    );
    assert_eq!(
        model("{ diffuse: {} }"),
        BsdfModel::Diffuse {
            reflectance: constant([0.5; 3])
        }
    );
}

#[test]
fn conductor_presets_resolve_by_name_and_symbol() {
    let gold = model("{ conductor: { preset: gold } }");
    assert_eq!(gold, model("{ conductor: { preset: Au } }"));
    let BsdfModel::Conductor {
        fresnel:
            ConductorModel::Complex {
                eta: ColorSource::Constant(eta),
                k: ColorSource::Constant(k),
            },
        tint,
        roughness,
    } = gold
    else {
        panic!("gold is a complex index: {gold:?}");
    };
    assert_eq!((tint, roughness), (constant([1.0; 3]), None));
    // Gold reflects red almost fully and blue little: measured normal-incidence reflectance is
    // about 0.95 at 650 nm and 0.37 at 450 nm (Johnson and Christy 1972).
    let red = normal_reflectance(eta.x, k.x);
    let blue = normal_reflectance(eta.z, k.z);
    assert!(red > 0.9 && (0.25..0.45).contains(&blue), "{red} {blue}");
    // Aluminium and silver are bright and nearly grey (above 0.85 in every channel).
    for name in ["aluminium", "Al", "silver", "Ag"] {
        let BsdfModel::Conductor {
            fresnel:
                ConductorModel::Complex {
                    eta: ColorSource::Constant(eta),
                    k: ColorSource::Constant(k),
                },
            ..
        } = model(&format!("{{ conductor: {{ preset: {name} }} }}"))
        else {
            panic!("{name} is a complex index");
        };
        for c in 0..3 {
            let r = normal_reflectance(eta[c], k[c]);
            assert!(r > 0.85, "{name} channel {c}: {r}");
        }
    }
    // Copper reflects red (about 0.9 at 650 nm) far more than blue (about 0.55 at 450 nm).
    let copper = model("{ conductor: { preset: copper } }");
    assert_eq!(copper, model("{ conductor: { preset: Cu } }"));
    let BsdfModel::Conductor {
        fresnel:
            ConductorModel::Complex {
                eta: ColorSource::Constant(eta),
                k: ColorSource::Constant(k),
            },
        ..
    } = copper
    else {
        panic!("copper is a complex index");
    };
    let (red, blue) = (
        normal_reflectance(eta.x, k.x),
        normal_reflectance(eta.z, k.z),
    );
    assert!(red > 0.85 && (0.4..0.7).contains(&blue), "{red} {blue}");
}

#[test]
fn conductor_takes_an_index_a_reflectance_or_is_a_perfect_mirror() {
    assert_eq!(
        model("{ conductor: { eta: [0.2, 0.9, 1.1], k: [3.9, 2.4, 2.1], tint: [1, 0.5, 0.5] } }"),
        BsdfModel::Conductor {
            fresnel: ConductorModel::Complex {
                eta: constant([0.2, 0.9, 1.1]),
                k: constant([3.9, 2.4, 2.1]),
            },
            tint: constant([1.0, 0.5, 0.5]),
            roughness: None,
        }
    );
    assert_eq!(
        model("{ conductor: {} }"),
        BsdfModel::Conductor {
            fresnel: ConductorModel::Reflectance(constant([1.0; 3])),
            tint: constant([1.0; 3]),
            roughness: None,
        }
    );
}

#[test]
fn alpha_is_isotropic_or_anisotropic() {
    let BsdfModel::Conductor { roughness, .. } =
        model("{ conductor: { reflectance: [0.9, 0.9, 0.9], alpha: [0.1, 0.3] } }")
    else {
        panic!()
    };
    assert_eq!(
        roughness,
        Some(Roughness {
            alpha_u: ScalarSource::Constant(0.1),
            alpha_v: ScalarSource::Constant(0.3),
        })
    );
    let BsdfModel::Dielectric { roughness, .. } = model("{ dielectric: { alpha: 0.2 } }") else {
        panic!()
    };
    assert_eq!(
        roughness,
        Some(Roughness::isotropic(ScalarSource::Constant(0.2)))
    );
}

#[test]
fn dielectric_index_is_interior_over_exterior() {
    // Glass in water: 1.5 / 1.33.
    assert_eq!(
        model("{ dielectric: { ior: 1.5, exterior_ior: 1.33, transmittance: [1, 0.9, 0.8] } }"),
        BsdfModel::Dielectric {
            ior: ScalarSource::Constant(1.5 / 1.33),
            roughness: None,
            reflectance: constant([1.0; 3]),
            transmittance: constant([1.0, 0.9, 0.8]),
        }
    );
    // Defaults: glass 1.5 in air, smooth, untinted.
    assert_eq!(
        model("{ dielectric: {} }"),
        BsdfModel::Dielectric {
            ior: ScalarSource::Constant(1.5),
            roughness: None,
            reflectance: constant([1.0; 3]),
            transmittance: constant([1.0; 3]),
        }
    );
    // A textured index is divided through its range: [1.4, 1.6] / 2 = [0.7, 0.8].
    let BsdfModel::Dielectric {
        ior: ScalarSource::Texture(t),
        ..
    } = model("{ dielectric: { ior: { noise: {}, range: [1.4, 1.6] }, exterior_ior: 2 } }")
    else {
        panic!("the index is textured")
    };
    assert!(
        (t.low - 0.7).abs() < 1e-6 && (t.high - 0.8).abs() < 1e-6,
        "{t:?}"
    );
}

#[test]
fn thin_dielectric_and_plastic_defaults() {
    assert_eq!(
        model("{ thin_dielectric: { ior: 1.6, reflectance: [0.5, 0.5, 0.5] } }"),
        BsdfModel::ThinDielectric {
            ior: ScalarSource::Constant(1.6),
            reflectance: constant([0.5; 3]),
            transmittance: constant([1.0; 3]),
        }
    );
    assert_eq!(
        model("{ plastic: {} }"),
        BsdfModel::Plastic {
            diffuse: constant([0.5; 3]),
            specular: constant([1.0; 3]),
            ior: ScalarSource::Constant(1.49),
            roughness: None,
            nonlinear: false,
        }
    );
    assert_eq!(
        model("{ plastic: { diffuse: [0.8, 0.1, 0.1], alpha: 0.3, nonlinear: true, ior: 1.5, exterior_ior: 1.25 } }"),
        BsdfModel::Plastic {
            diffuse: constant([0.8, 0.1, 0.1]),
            specular: constant([1.0; 3]),
            ior: ScalarSource::Constant(1.2),
            roughness: Some(ScalarSource::Constant(0.3)),
            nonlinear: true,
        }
    );
}

#[test]
fn textured_bsdf_parameters_are_textures_and_get_placed_copies() {
    let BsdfModel::Diffuse { reflectance } =
        model("{ diffuse: { reflectance: { checker: {}, colors: [[1, 0, 0], [0, 0, 1]] } } }")
    else {
        panic!()
    };
    assert!(matches!(reflectance, ColorSource::Texture(_)));
    // Only the roughness is textured (the Whitted look is constant): moved objects still get
    // their own copy, which knows the object's frame.
    let scene = load(&format!(
        "{CAMERA}materials:\n  brushed: {{ bsdf: {{ conductor: {{ preset: silver, alpha: {{ noise: {{}}, range: [0.1, 0.4] }} }} }} }}\nobjects:\n  - sphere: {{ radius: 1 }}\n    material: brushed\n  - sphere: {{ radius: 1 }}\n    material: brushed\n    transform: [ {{ translate: [3, 0, 0] }} ]\n"
    ))
    .unwrap()
    .scene;
    let [first, second] = [0, 1].map(|i| &scene.materials[scene.shape_material[i] as usize]);
    assert_ne!(scene.shape_material[0], scene.shape_material[1]);
    assert!(first.textures.is_none() && first.bsdf == second.bsdf);
    let moved = second
        .object_from_world
        .transform_point3(Vec3::new(3.0, 0.0, 0.0));
    assert!(close(moved, Vec3::ZERO), "{moved}");
}

#[test]
fn whitted_look_of_diffuse_and_conductors() {
    let m = material("{ bsdf: { diffuse: { reflectance: [0.2, 0.4, 0.6] } } }");
    assert_eq!(m.color, Vec3::new(0.2, 0.4, 0.6));
    assert_eq!(
        (m.diffuse, m.ambient, m.specular, m.reflection),
        (1.0, 1.0, 0.0, 0.0)
    );

    // A smooth conductor of eta 0.2, k 3: a tinted mirror of its normal-incidence reflectance.
    let m = material(
        "{ bsdf: { conductor: { eta: [0.2, 0.2, 0.2], k: [3, 3, 3], tint: [1, 0.5, 1] } } }",
    );
    let r = normal_reflectance(0.2, 3.0);
    assert!(close(
        m.reflection_color * m.reflection,
        Vec3::new(r, 0.5 * r, r)
    ));
    assert_eq!(
        (m.color, m.diffuse, m.ambient, m.specular),
        (Vec3::ZERO, 0.0, 0.0, 0.0)
    );

    // Rough (α = 0.5): a Blinn highlight of exponent 2/α² − 2 = 6, weight 1 − α/2.
    let m = material("{ bsdf: { conductor: { preset: gold, alpha: 0.5 } } }");
    assert_eq!(m.highlight, Highlight::Blinn);
    assert!((m.shininess - 6.0).abs() < 1e-5 && (m.specular - 0.75).abs() < 1e-6);
    assert_eq!(m.reflection, 1.0);
}

#[test]
fn whitted_look_of_dielectrics_and_plastic() {
    let m = material("{ bsdf: { dielectric: { ior: 1.33, transmittance: [0.9, 1, 1] } } }");
    assert_eq!(
        (m.transmission, m.ior, m.fresnel),
        (1.0, 1.33, Fresnel::Exact)
    );
    assert_eq!((m.diffuse, m.color), (0.0, Vec3::new(0.9, 1.0, 1.0)));

    // A thin sheet of 1.5 does not bend rays and reflects 2R / (1 + R), R = 0.04.
    let m = material("{ bsdf: { thin_dielectric: {} } }");
    let sheet = 2.0 * 0.04 / 1.04;
    assert!((m.reflection - sheet).abs() < 1e-6 && (m.transmission - (1.0 - sheet)).abs() < 1e-6);
    assert_eq!(m.ior, 1.0);

    // Smooth plastic of 1.5: its diffuse colour and a mirror of R = 0.04, no highlight.
    let m = material("{ bsdf: { plastic: { diffuse: [0.8, 0.1, 0.1], ior: 1.5 } } }");
    assert_eq!(
        (m.color, m.diffuse, m.specular),
        (Vec3::new(0.8, 0.1, 0.1), 1.0, 0.0)
    );
    assert!((m.reflection - 0.04).abs() < 1e-6 && m.fresnel == Fresnel::None);
    // Rough plastic (α = 0.1): a full Blinn highlight of exponent 198, no mirror.
    let m = material("{ bsdf: { plastic: { alpha: 0.1 } } }");
    assert_eq!(
        (m.specular, m.reflection, m.highlight),
        (1.0, 0.0, Highlight::Blinn)
    );
    assert!((m.shininess - 198.0).abs() < 1e-2);
}

#[test]
fn whitted_keys_written_beside_bsdf_win() {
    let m = material(
        "{ bsdf: { conductor: { preset: gold, alpha: 0.5 } }, reflection: 0.3, specular: 0, color: [1, 0, 0], highlight: phong }",
    );
    assert_eq!((m.reflection, m.specular, m.color), (0.3, 0.0, Vec3::X));
    assert_eq!(m.highlight, Highlight::Phong);
    // Not written: still the fallback's.
    assert_eq!(m.diffuse, 0.0);
    let m = material("{ bsdf: { dielectric: {} }, ior: 1.2, fresnel: schlick, diffuse: 0.5 }");
    assert_eq!(
        (m.ior, m.fresnel, m.diffuse, m.ambient),
        (1.2, Fresnel::Schlick, 0.5, 0.5)
    );
    assert!(m.bsdf.is_some());
}

#[test]
fn image_keys_set_the_integrator_and_path_options() {
    let scene = load(&format!(
        "{CAMERA}image: {{ integrator: path, clamp: 20, rr_depth: 3, mis: false }}\n"
    ))
    .unwrap()
    .scene;
    assert_eq!(scene.integrator, IntegratorKind::Path);
    assert_eq!(
        scene.path,
        PathOptions {
            clamp: Some(20.0),
            rr_depth: 3,
            mis: false
        }
    );
    let scene = load(&format!("{CAMERA}image: {{ width: 8 }}\n"))
        .unwrap()
        .scene;
    assert_eq!(scene.integrator, IntegratorKind::Whitted);
    assert_eq!(scene.path, PathOptions::default());
    let scene = load(&format!("{CAMERA}image: {{ integrator: whitted }}\n"))
        .unwrap()
        .scene;
    assert_eq!(scene.integrator, IntegratorKind::Whitted);
}

#[test]
fn bad_values_are_reported_at_their_place() {
    let (line, column, message) = error(&format!(
        "{CAMERA}materials:\n  m: {{ bsdf: {{ conductor: {{ preset: gld }} }} }}\n"
    ));
    assert_eq!((line, column), (3, 37), "{message}");
    assert!(
        message.contains("unknown conductor preset `gld`")
            && message.contains("did you mean `gold`?"),
        "{message}"
    );

    let (line, column, message) = error(&format!(
        "{CAMERA}materials:\n  m:\n    bsdf:\n      dielectric:\n        alpha: 2\n"
    ));
    assert_eq!((line, column), (6, 16), "{message}");
    assert!(
        message.contains("from 0 to 1") && message.contains('2'),
        "{message}"
    );

    let (line, column, message) = error(&format!(
        "{CAMERA}materials:\n  m:\n    bsdf:\n      conductor: {{ alpha: [0.1, 1.5] }}\n"
    ));
    // At the second value of the pair.
    assert_eq!((line, column), (5, 33), "{message}");
    assert!(message.contains("from 0 to 1"), "{message}");

    let (line, column, message) = error(&format!("{CAMERA}image:\n  integrator: pth\n"));
    assert_eq!((line, column), (3, 15), "{message}");
    assert!(message.contains("did you mean `path`?"), "{message}");

    let (line, _, message) = error(&format!("{CAMERA}image:\n  rr_depth: 0\n"));
    assert_eq!(line, 3, "{message}");
    let (line, _, message) = error(&format!("{CAMERA}image:\n  clamp: -1\n"));
    assert_eq!(line, 3, "{message}");

    let (line, _, message) = error(&format!(
        "{CAMERA}materials:\n  m:\n    bsdf:\n      dielectric:\n        ior: 0\n"
    ));
    assert_eq!(line, 6, "{message}");
    assert!(message.contains("above 0"), "{message}");

    let (line, column, message) = error(&format!(
        "{CAMERA}materials:\n  m:\n    bsdf:\n      conductor:\n        preset: gold\n        reflectance: [1, 1, 1]\n"
    ));
    assert_eq!((line, column), (7, 22), "{message}");
    assert!(message.contains("`preset` and `reflectance`"), "{message}");

    let (line, _, message) = error(&format!(
        "{CAMERA}materials:\n  m:\n    bsdf:\n      conductor:\n        eta: [1, 1, 1]\n"
    ));
    assert_eq!(line, 6, "{message}");
    assert!(message.contains("needs its `k`"), "{message}");

    let (line, _, message) = error(&format!(
        "{CAMERA}materials:\n  m:\n    bsdf:\n      plastic: {{ alpha: {{ noise: {{}}, range: [0, 3] }} }}\n"
    ));
    assert_eq!(line, 5, "{message}");
    assert!(message.contains("[0, 1]"), "{message}");

    let (line, _, message) = error(&format!(
        "{CAMERA}materials:\n  m:\n    bsdf:\n      metal: {{}}\n"
    ));
    assert_eq!(line, 5, "{message}");
    assert!(message.contains("metal"), "{message}");
}

#[test]
fn the_path_materials_example_loads_with_every_kind() {
    let path = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/path-materials.yaml"
    ));
    let loaded = format::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let scene = loaded.scene;
    assert_eq!(scene.integrator, IntegratorKind::Path);
    assert_eq!(
        (scene.width, scene.height, scene.samples_per_pixel),
        (160, 120, 16)
    );
    let kinds: Vec<&str> = scene
        .materials
        .iter()
        .filter_map(|m| m.bsdf.as_deref())
        .map(|b| match b {
            BsdfModel::Diffuse { .. } => "diffuse",
            BsdfModel::Conductor { .. } => "conductor",
            BsdfModel::Dielectric { .. } => "dielectric",
            BsdfModel::ThinDielectric { .. } => "thin_dielectric",
            BsdfModel::Plastic { .. } => "plastic",
            BsdfModel::MetallicRoughness { .. } => "metallic_roughness",
        })
        .collect();
    for kind in [
        "diffuse",
        "conductor",
        "dielectric",
        "thin_dielectric",
        "plastic",
    ] {
        assert!(kinds.contains(&kind), "no {kind} in {kinds:?}");
    }
    assert!(scene
        .materials
        .iter()
        .any(|m| m.emission.max_element() > 0.0));
}

#[test]
fn the_schema_describes_the_new_keys() {
    let schema: serde_json::Value = serde_json::from_str(&native::schema()).unwrap();
    let validator = jsonschema::validator_for(&schema).expect("the schema is valid");
    let check = |text: &str| {
        let value: serde_json::Value = serde_saphyr::from_str(text).unwrap();
        validator.is_valid(&value)
    };
    let scene = |material: &str, image: &str| {
        format!("{CAMERA}image: {{ {image} }}\nmaterials:\n  m: {material}\n")
    };
    let good = scene(
        "{ bsdf: { conductor: { preset: gold, alpha: [0.1, 0.2] } }, specular: 0 }",
        "integrator: path, clamp: 10, rr_depth: 2, mis: false",
    );
    assert!(check(&good));
    load(&good).unwrap();
    for (material, image) in [
        ("{ bsdf: { conductor: { alpha: 2 } } }", "integrator: path"),
        (
            "{ bsdf: { plastic: { alpha: [0.1, 0.2] } } }",
            "integrator: path",
        ),
        ("{ bsdf: { diffuse: {}, plastic: {} } }", "integrator: path"),
        ("{ bsdf: { dielectric: { ior: 0 } } }", "integrator: path"),
        (
            "{ bsdf: { diffuse: { colour: [1, 1, 1] } } }",
            "integrator: path",
        ),
        ("{ bsdf: { diffuse: {} } }", "integrator: pth"),
        ("{ bsdf: { diffuse: {} } }", "rr_depth: 0"),
        ("{ bsdf: { diffuse: {} } }", "clamp: 0"),
    ] {
        let text = scene(material, image);
        assert!(!check(&text), "the schema accepts {text}");
        assert!(load(&text).is_err(), "the reader accepts {text}");
    }
}
