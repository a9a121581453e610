//! The NFF entity grammar: the view, background, lights, fills (materials), spheres, cones and
//! polygons, read from one chunk into the [`State`] of everything read so far, and the scene built
//! from that state once the whole file is read. What the SPD protocol leaves implicit is decided
//! here: light and ambient intensities, degenerate shapes skipped with a warning, a primitive
//! number for every entity, skipped or not.

use super::input::file_error;
use super::lexer::{Lexer, Tail, Token};
use super::parser::Parser;
use super::{LoadError, Loaded, Location, Warning};
use crate::camera::Camera;
use crate::light::{spd_intensity, Light};
use crate::limits::MAX_PIXELS;
use crate::material::Material;
use crate::scene::Scene;
use crate::shape::{polygon_parts_into, Cone, Shape, SharedVertices, Sphere};
use glam::Vec3;
use std::path::Path;

/// Larger images than this many pixels on a side are refused as absurd.
pub const MAX_RESOLUTION: u32 = 65_536;

/// More vertices than this in one polygon are refused as absurd.
const MAX_POLYGON_VERTICES: usize = 1 << 20;

/// The scene's primitive arrays, filled while parsing (moved into the scene, never copied).
#[derive(Default)]
pub(super) struct Shapes {
    pub(super) shapes: Vec<Shape>,
    pub(super) materials: Vec<u32>,
    pub(super) ids: Vec<u32>,
    /// The vertex normals of the smooth (`pp`) triangles made since the chunk began, given to
    /// them in one shared table when it ends ([`Shapes::share_normals`]).
    normals: SharedVertices,
}

impl Shapes {
    pub(super) fn push(&mut self, shape: Shape, material: u32, id: u32) {
        self.shapes.push(shape);
        self.materials.push(material);
        self.ids.push(id);
    }

    /// Gives the smooth triangles made since the last call their vertex normals.
    fn share_normals(&mut self) {
        self.normals.share(&mut self.shapes);
    }
}

/// The `v` entity: where the camera is and the image's size; `line` for its errors.
pub(super) struct View {
    pub(super) from: Vec3,
    pub(super) at: Vec3,
    pub(super) up: Vec3,
    pub(super) angle: f32,
    pub(super) width: u32,
    pub(super) height: u32,
    pub(super) line: usize,
}

/// Everything read so far; chunks are parsed into it in file order.
pub(super) struct State {
    pub(super) view: Option<View>,
    pub(super) background: Vec3,
    /// Lights whose colour was not given get the protocol intensity once their number is known.
    pub(super) lights: Vec<(Vec3, Option<Vec3>)>,
    pub(super) materials: Vec<Material>,
    /// An index into `materials`, or [`INHERITED`] in a piece before its first `f`.
    pub(super) current_material: u32,
    pub(super) shapes: Shapes,
    pub(super) primitive_number: u32,
    pub(super) warnings: Vec<Warning>,
    pub(super) any_token: bool,
    /// The entities as written, kept only for `lucent convert`.
    pub(super) record: Option<Vec<Entity>>,
    /// The line of the first view read into this state, and whether a background was: a piece
    /// parsed on its own learns only when merged whether a view or background came before.
    pub(super) first_view_line: Option<usize>,
    pub(super) background_set: bool,
}

/// A piece's material before its first `f`: whichever was current where the piece begins.
pub(super) const INHERITED: u32 = u32::MAX;

/// An NFF entity with its values as read, for conversion to another format.
#[derive(Clone, Debug, PartialEq)]
pub enum Entity {
    Fill(Material),
    Sphere {
        center: Vec3,
        radius: f32,
    },
    Cone {
        base: Vec3,
        base_radius: f32,
        apex: Vec3,
        apex_radius: f32,
    },
    Polygon {
        vertices: Vec<Vec3>,
        normals: Vec<Vec3>,
    },
}

impl State {
    pub(super) fn new() -> State {
        State {
            view: None,
            background: Vec3::ZERO,
            lights: Vec::new(),
            materials: vec![Material::default()],
            current_material: 0,
            shapes: Shapes::default(),
            primitive_number: 0,
            warnings: Vec::new(),
            any_token: false,
            record: None,
            first_view_line: None,
            background_set: false,
        }
    }
}

/// The warning a second `v` gets.
pub(super) const SECOND_VIEW: &str = "a second view replaces the first";

/// Parses one chunk of text (its first line `first_line`, followed by `tail`) into `state`.
pub(super) fn parse_chunk(
    text: &str,
    first_line: usize,
    tail: Option<&Tail>,
    path: &Path,
    state: &mut State,
) -> Result<(), LoadError> {
    let mut p = Parser {
        lexer: Lexer::new(text, first_line, tail),
        path,
        warnings: Vec::new(),
    };
    let result = parse_entities(&mut p, state);
    state.shapes.share_normals();
    state.warnings.append(&mut p.warnings);
    result
}

fn parse_entities(p: &mut Parser, state: &mut State) -> Result<(), LoadError> {
    while let Some(token) = p.lexer.next() {
        state.any_token = true;
        match token.text {
            "v" => {
                if state.view.is_some() {
                    p.warn(token.line, SECOND_VIEW.into());
                } else if state.first_view_line.is_none() {
                    state.first_view_line = Some(token.line);
                }
                state.view = Some(parse_view(p, token)?);
            }
            "b" => {
                state.background = Vec3::new(
                    p.number("background red")?,
                    p.number("background green")?,
                    p.number("background blue")?,
                );
                state.background_set = true;
                p.finish_line("background");
            }
            "l" => {
                let position = p.vector("light position")?;
                let color = if p.lexer.more_on_line() {
                    Some(Vec3::new(
                        p.number("light red")?,
                        p.number("light green")?,
                        p.number("light blue")?,
                    ))
                } else {
                    None
                };
                state.lights.push((position, color));
                p.finish_line("light");
            }
            "f" => {
                let color = Vec3::new(
                    p.number("fill red")?,
                    p.number("fill green")?,
                    p.number("fill blue")?,
                );
                let kd = p.number("fill Kd, the diffuse weight")?;
                let ks = p.number("fill Ks, the specular weight")?;
                let shine = p.number("fill Shine, the Phong exponent")?;
                let t = p.number("fill T, the transmittance")?;
                let ior = p.number("fill index of refraction")?;
                if t > 0.0 && ior <= 0.0 {
                    p.warn(
                        token.line,
                        format!("index of refraction {ior} is not positive; using 1"),
                    );
                }
                let material = Material::from_nff(color, kd, ks, shine, t, ior);
                if let Some(record) = &mut state.record {
                    record.push(Entity::Fill(material.clone()));
                }
                state.materials.push(material);
                state.current_material = (state.materials.len() - 1) as u32;
                p.finish_line("fill");
            }
            "s" => {
                let center = p.vector("sphere centre")?;
                let radius = p.number("sphere radius")?;
                if let Some(record) = &mut state.record {
                    record.push(Entity::Sphere { center, radius });
                }
                if radius == 0.0 {
                    p.warn(token.line, "sphere of radius 0 skipped".into());
                } else {
                    state.shapes.push(
                        Shape::Sphere(Sphere::new(center, radius)),
                        state.current_material,
                        state.primitive_number,
                    );
                }
                state.primitive_number += 1;
                p.finish_line("sphere");
            }
            "c" => {
                let base = p.vector("cone base")?;
                let base_radius = p.number("cone base radius")?;
                let apex = p.vector("cone apex")?;
                let apex_radius = p.number("cone apex radius")?;
                if let Some(record) = &mut state.record {
                    record.push(Entity::Cone {
                        base,
                        base_radius,
                        apex,
                        apex_radius,
                    });
                }
                if (base_radius < 0.0) != (apex_radius < 0.0)
                    && base_radius != 0.0
                    && apex_radius != 0.0
                {
                    p.warn(
                        token.line,
                        "cone radii of mixed sign: both are used by magnitude, seen from outside"
                            .into(),
                    );
                }
                match Cone::new(base, base_radius, apex, apex_radius) {
                    Some(cone) => state.shapes.push(
                        Shape::Cone(cone),
                        state.current_material,
                        state.primitive_number,
                    ),
                    None => p.warn(
                        token.line,
                        "degenerate cone (zero length or both radii 0) skipped".into(),
                    ),
                }
                state.primitive_number += 1;
                p.finish_line("cone");
            }
            "p" | "pp" => {
                let patch = token.text == "pp";
                let count = p.integer("the vertex count", 0, MAX_POLYGON_VERTICES as u64)? as usize;
                if count < 3 {
                    return Err(p.error(
                        Some(token),
                        format!("a polygon needs at least 3 vertices, this one declares {count}"),
                    ));
                }
                p.finish_line("vertex count");
                // On the stack for triangles and quads (nearly every polygon of a scene).
                let mut vertices = smallvec::SmallVec::<[Vec3; 4]>::with_capacity(count);
                let mut normals = smallvec::SmallVec::<[Vec3; 4]>::new();
                for i in 0..count {
                    vertices.push(p.vector_with(|| format!("vertex {} of {count}", i + 1))?);
                    if patch {
                        normals.push(
                            p.vector_with(|| format!("normal of vertex {} of {count}", i + 1))?,
                        );
                    }
                    p.finish_line("vertex");
                }
                if let Some(record) = &mut state.record {
                    record.push(Entity::Polygon {
                        vertices: vertices.to_vec(),
                        normals: normals.to_vec(),
                    });
                }
                add_polygon(
                    p,
                    &mut state.shapes,
                    token.line,
                    &vertices,
                    &normals,
                    state.current_material,
                    state.primitive_number,
                );
                state.primitive_number += 1;
            }
            other => {
                return Err(p.error(
                    Some(token),
                    format!("unknown entity '{other}': expected one of v, b, l, f, c, s, p, pp (or a number belonging to the entity before)"),
                ));
            }
        }
    }

    Ok(())
}

/// The scene from everything read.
pub(super) fn finish(state: State, path: &Path) -> Result<Loaded, LoadError> {
    if !state.any_token {
        return Err(file_error(
            path,
            "empty file: expected an NFF scene (a 'v' view, lights and objects)".into(),
        ));
    }
    let Some(view) = state.view else {
        return Err(file_error(
            path,
            "no view: an NFF scene needs a 'v' entity (from, at, up, angle, hither, resolution)"
                .into(),
        ));
    };
    let camera = Camera::look_at_nff(view.from, view.at, view.up, view.angle).map_err(|e| {
        LoadError::At {
            location: Location {
                path: path.to_path_buf(),
                line: view.line,
                column: 1,
                text: "v".into(),
            },
            message: format!("invalid view: {e}"),
        }
    })?;
    let mut scene = Scene::new(camera, view.width, view.height);
    scene.background = state.background;
    let intensity = spd_intensity(state.lights.len());
    scene.ambient = Vec3::splat(intensity);
    scene.lights = state
        .lights
        .into_iter()
        // Opaque shadows and no falloff: the SPD protocol's lights.
        .map(|(position, color)| Light::point(position, color.unwrap_or(Vec3::splat(intensity))))
        .collect();
    scene.materials = state.materials;
    scene.shapes = state.shapes.shapes;
    scene.shape_material = state.shapes.materials;
    scene.shape_id = state.shapes.ids;
    Ok(Loaded {
        scene,
        warnings: state.warnings,
    })
}

fn parse_view(p: &mut Parser, v: Token) -> Result<View, LoadError> {
    let (mut from, mut at, mut up, mut angle, mut resolution) = (None, None, None, None, None);
    while let Some(t) = p.lexer.peek() {
        match t.text {
            "from" => {
                p.lexer.next();
                from = Some(p.vector("eye position")?);
            }
            "at" => {
                p.lexer.next();
                at = Some(p.vector("look-at point")?);
            }
            "up" => {
                p.lexer.next();
                up = Some(p.vector("up vector")?);
            }
            "angle" => {
                p.lexer.next();
                let token = p.lexer.peek();
                let a = p.number("field of view in degrees")?;
                if !(a > 0.0 && a < 180.0) {
                    return Err(p.error(
                        token,
                        format!("the view angle must be between 0 and 180 degrees, found {a}"),
                    ));
                }
                angle = Some(a);
            }
            "hither" => {
                p.lexer.next();
                p.number("hither distance")?;
            }
            "yon" => {
                p.lexer.next();
                p.number("yon distance")?;
            }
            "resolution" => {
                p.lexer.next();
                let token = p.lexer.peek();
                let w = p.integer("image width", 1, MAX_RESOLUTION as u64)? as u32;
                let h = p.integer("image height", 1, MAX_RESOLUTION as u64)? as u32;
                if w as u64 * h as u64 > MAX_PIXELS {
                    return Err(p.error(
                        token,
                        format!("resolution {w} x {h} is too large (at most {MAX_PIXELS} pixels)"),
                    ));
                }
                resolution = Some((w, h));
            }
            _ => break,
        }
        p.finish_line("view parameter");
    }
    let missing: Vec<&str> = [
        ("from", from.is_some()),
        ("at", at.is_some()),
        ("up", up.is_some()),
        ("angle", angle.is_some()),
        ("resolution", resolution.is_some()),
    ]
    .iter()
    .filter(|(_, present)| !present)
    .map(|(name, _)| *name)
    .collect();
    if !missing.is_empty() {
        let next = p.lexer.peek();
        return Err(p.error(
            next.or(Some(v)),
            format!(
                "incomplete view: expected {} (found {})",
                missing.join(", "),
                p.found(next)
            ),
        ));
    }
    let (from, at, up) = (
        from.unwrap_or_default(),
        at.unwrap_or_default(),
        up.unwrap_or_default(),
    );
    let (width, height) = resolution.unwrap_or((1, 1));
    Ok(View {
        from,
        at,
        up,
        angle: angle.unwrap_or(45.0),
        width,
        height,
        line: v.line,
    })
}

fn add_polygon(
    p: &mut Parser,
    shapes: &mut Shapes,
    line: usize,
    vertices: &[Vec3],
    normals: &[Vec3],
    material: u32,
    id: u32,
) {
    let what = match (vertices.len(), normals.is_empty()) {
        (3, _) => "degenerate triangle (no area) skipped",
        (_, false) => "degenerate polygonal patch (no area) skipped",
        _ => "degenerate polygon (no area) skipped",
    };
    let mut built = 0;
    polygon_parts_into(vertices, normals, |shape, corner_normals| {
        if let Some(n) = corner_normals {
            shapes.normals.add(shapes.shapes.len(), n);
        }
        shapes.push(shape, material, id);
        built += 1;
    });
    if built == 0 {
        p.warn(line, what.into());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::format::nff::tests::{error, parse_str, VIEW};

    #[test]
    fn every_entity() {
        let text = format!(
            "# comment\r\nb 0.1 0.2 0.3\r\n{VIEW}l 1 2 3\nl 4 5 6 0.5 0.5 0.5\nf 1 0 0 0.8 0.2 10 0 1\n\n\
             s 0 0 0 1\nc 0 0 0 1 0 1 0 0.5\nc 0 0 0 1\n  0 2 0 1\np 3\n0 0 0\n1 0 0\n0 1 0\np 4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n\
             pp 3\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n"
        );
        let loaded = parse_str(&text).unwrap();
        let s = &loaded.scene;
        assert_eq!((s.width, s.height), (64, 48));
        assert_eq!(s.background, Vec3::new(0.1, 0.2, 0.3));
        assert_eq!(s.lights.len(), 2);
        let i = 2f32.sqrt() / 4.0;
        assert_eq!(
            s.lights[0],
            Light::point(Vec3::new(1.0, 2.0, 3.0), Vec3::splat(i))
        );
        assert_eq!(
            s.lights[1],
            Light::point(Vec3::new(4.0, 5.0, 6.0), Vec3::splat(0.5))
        );
        assert_eq!(s.ambient, Vec3::splat(i));
        let kinds: Vec<_> = s.shapes.iter().map(|s| s.kind()).collect();
        assert_eq!(
            kinds,
            ["sphere", "cone", "cone", "triangle", "polygon", "triangle"]
        );
        assert_eq!(s.shape_id, [0, 1, 2, 3, 4, 5]);
        assert!(s.shape_material.iter().all(|&m| m == 1));
        assert_eq!(s.materials[1].color, Vec3::X);
        assert!(matches!(&s.shapes[5], Shape::Triangle(t) if t.normals().is_some()));
        assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    }

    #[test]
    fn extra_fields_warn_and_degenerates_are_skipped() {
        let text = format!("{VIEW}l 1 2 3 1 1 1 9\nf 1 1 1 1 0 1 0 1 extra\ns 0 0 0 1\np 3\n0 0 0\n1 0 0\n2 0 0\ns 1 1 1 1\n");
        let loaded = parse_str(&text).unwrap();
        assert_eq!(loaded.warnings.len(), 3, "{:?}", loaded.warnings);
        assert_eq!(loaded.warnings[0].line, 8);
        assert!(loaded.warnings[2].message.contains("degenerate"));
        // The skipped polygon keeps its number: the last sphere is primitive 2.
        assert_eq!(loaded.scene.shape_id, [0, 2]);
    }

    #[test]
    fn bad_views() {
        let e = error("s 0 0 0 1\n");
        assert!(e.contains("no view"), "{e}");
        let e = error("v\nfrom 1 1 1\nat 1 1 1\nup 0 0 1\nangle 45\nhither 1\nresolution 10 10\n");
        assert!(
            e.contains("test.nff:1:1: invalid view: the eye position equals the look-at point"),
            "{e}"
        );
        let e = error("v\nfrom 0 0 5\nat 0 0 0\nup 0 0 1\nangle 45\nhither 1\nresolution 10 10\n");
        assert!(e.contains("parallel"), "{e}");
        let e = error("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\nresolution 0 10\n");
        assert!(
            e.contains("test.nff:7:12: image width must be between 1 and 65536, found 0"),
            "{e}"
        );
        let e =
            error("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\nresolution 100000 10\n");
        assert!(e.contains("image width must be between"), "{e}");
        let e = error("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\nresolution -5 10\n");
        assert!(
            e.contains("expected a whole number (image width), found '-5'"),
            "{e}"
        );
        let e = error(
            "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\nresolution 60000 60000\n",
        );
        assert!(e.contains("too large"), "{e}");
        let e = error("v\nfrom 0 0 5\nat 0 0 0\nangle 45\nresolution 10 10\ns 0 0 0 1\n");
        assert!(
            e.contains("incomplete view: expected up (found 's')"),
            "{e}"
        );
        let e = error("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 200\nresolution 10 10\n");
        assert!(
            e.contains("test.nff:5:7: the view angle must be between 0 and 180"),
            "{e}"
        );
    }
}
