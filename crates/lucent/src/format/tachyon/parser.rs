//! The Tachyon grammar: the scene header (BEGIN_SCENE, RESOLUTION), CAMERA, SHADER_MODE, lights,
//! background, fog, textures and every object, read from one chunk's words into the [`State`],
//! with errors that name file, line and column and what was expected.

use super::build::{point_light, sky, spot_light, Names, State, Texture};
use super::fields::{Parser, Token};
use super::settings::{camera, fog, shader_mode};
use super::LoadError;
use crate::background::Backdrop;
use crate::light::{Light, LightKind, Shadows};
use crate::limits::MAX_PIXELS;
use crate::shape::{
    Cone, Disc, InfiniteCylinder, Plane, Shape, Sphere, Triangle, TriangleAttributes,
};
use glam::Vec3;
use std::path::Path;

/// Larger images than this many pixels on a side are refused as absurd.
pub const MAX_RESOLUTION: u32 = 65_536;

/// More vertices than this in one vertex array are refused as absurd.
const MAX_VERTICES: u64 = 1 << 31;

/// The statements a chunk may be cut before: each object keyword with the words its statement
/// starts with (`""`: any word, a number), enough of them that no name can look like the
/// statement's start in a valid file. A line starting with an object keyword may be a name
/// instead (a texture named `TRI` on the line after a sphere's fields, an image named `Sphere`
/// before its `Center x y z Rotate ...`); a name is always followed by a statement keyword (or
/// by `AMBIENT` after TEXDEF's name, by `CENTER x y z ROTATE` after an image name), never by
/// these words. TEXDEF, TEXALIAS and END_SCENE take any name after them, so no cut is made
/// before them (a piece stops there anyway).
pub(super) const CUT_STATEMENTS: [(&str, &[&str]); 12] = [
    ("SPHERE", &["CENTER", "", "", "", "RAD"]),
    ("FCYLINDER", &["BASE"]),
    ("CYLINDER", &["CENTER", "", "", "", "AXIS"]),
    ("RING", &["CENTER", "", "", "", "NORMAL"]),
    ("TRI", &["V0"]),
    ("STRI", &["V0"]),
    ("VCSTRI", &["V0"]),
    ("PLANE", &["CENTER", "", "", "", "NORMAL"]),
    ("VERTEXARRAY", &["NUMVERTS"]),
    ("LIGHT", &["CENTER", "", "", "", "RAD"]),
    ("DIRECTIONAL_LIGHT", &["DIRECTION"]),
    ("SPOTLIGHT", &["CENTER", "", "", "", "RAD"]),
];

/// What a file may include: the includer's directory, and how deep includes go; and whether
/// the text is a piece parsed on its own ([`super::pieces`]).
#[derive(Clone, Copy)]
pub(super) struct Context<'a> {
    pub(super) path: &'a Path,
    pub(super) depth: usize,
    /// A piece parsed on its own, beside the text before it: the names defined before the
    /// chunk. Such a parse reads objects and lights only and stops before anything else, which
    /// needs the scene read before it (a definition, a setting, an include, the scene's end).
    pub(super) piece: Option<&'a Names>,
}

impl Context<'_> {
    /// The texture named `name` by a TEXDEF or TEXALIAS before.
    fn named(&self, state: &State, name: &str) -> Option<Texture> {
        self.piece.unwrap_or(&state.named).get(name).copied()
    }
}

/// How a parse of a text ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Flow {
    /// At the end of the text.
    Done,
    /// A piece's parse, before an item that needs the scene read before it: the parser's next
    /// token is that item's keyword.
    Stopped,
}

/// Parses one chunk into `state`: the header until BEGIN_SCENE, then objects until END_SCENE;
/// the smooth triangles it made get their normals, in one table they share.
pub(super) fn parse_chunk(
    p: &mut Parser,
    state: &mut State,
    context: &Context,
) -> Result<Flow, LoadError> {
    let flow = parse_items(p, state, context);
    state.share_normals();
    flow
}

fn parse_items(p: &mut Parser, state: &mut State, context: &Context) -> Result<Flow, LoadError> {
    while let Some(token) = p.lexer.next() {
        if state.ended {
            state.warn_once(p.path, token.line, "text after END_SCENE ignored");
            continue;
        }
        if !state.begun {
            if context.piece.is_some() {
                p.lexer.put_back(token);
                return Ok(Flow::Stopped);
            }
            if !token.is("BEGIN_SCENE") {
                return Err(p.error(
                    Some(token),
                    format!("expected BEGIN_SCENE, found '{}'", token.text),
                ));
            }
            state.begun = true;
            p.keyword("RESOLUTION")?;
            let (line, column) = p.lexer.next_start();
            let w = p.integer("image width", 1, MAX_RESOLUTION as i64)? as u32;
            let h = p.integer("image height", 1, MAX_RESOLUTION as i64)? as u32;
            if w as u64 * h as u64 > MAX_PIXELS {
                return Err(p.error_at(
                    line,
                    column,
                    format!("resolution {w} x {h} is too large (at most {MAX_PIXELS} pixels)"),
                ));
            }
            state.resolution = Some((w, h));
            continue;
        }
        if !object(p, state, token, context)? {
            p.lexer.put_back(token);
            return Ok(Flow::Stopped);
        }
    }
    Ok(Flow::Done)
}

/// One top-level object or declaration, its keyword already read; false, having read nothing
/// more, where a piece parsed on its own stops before it.
fn object(
    p: &mut Parser,
    state: &mut State,
    token: Token,
    context: &Context,
) -> Result<bool, LoadError> {
    let t = token.text;
    let is = |k: &str| t.eq_ignore_ascii_case(k);
    // Checked only in the branches of what a piece stops before, not for every object.
    let alone = context.piece.is_some();
    if is("SPHERE") {
        let center = p.keyed_vector("CENTER")?;
        let radius = p.keyed_number("RAD")?;
        let material = texture(p, state, context)?;
        if radius > 0.0 {
            state.push(Shape::Sphere(Sphere::new(center, radius)), material);
        } else {
            state.warn(
                p.path,
                token.line,
                format!("sphere of radius {radius} skipped"),
            );
        }
    } else if is("FCYLINDER") {
        let base = p.keyed_vector("BASE")?;
        let apex = p.keyed_vector("APEX")?;
        let radius = p.keyed_number("RAD")?;
        let material = texture(p, state, context)?;
        // Tachyon's finite cylinder is open: VMD writes its caps as RINGs.
        match Cone::new(base, radius, apex, radius).filter(|_| radius > 0.0) {
            Some(cone) => state.push(Shape::Cone(cone), material),
            None => state.warn(
                p.path,
                token.line,
                "degenerate FCYLINDER (zero length or radius) skipped".into(),
            ),
        }
    } else if is("CYLINDER") {
        let center = p.keyed_vector("CENTER")?;
        let axis = p.keyed_vector("AXIS")?;
        let radius = p.keyed_number("RAD")?;
        let material = texture(p, state, context)?;
        match InfiniteCylinder::new(center, axis, radius) {
            Some(c) => state.push(Shape::InfiniteCylinder(c), material),
            None => state.warn(
                p.path,
                token.line,
                "degenerate CYLINDER (zero axis or radius) skipped".into(),
            ),
        }
    } else if is("RING") {
        let center = p.keyed_vector("CENTER")?;
        let normal = p.keyed_vector("NORMAL")?;
        let inner = p.keyed_number("INNER")?;
        let outer = p.keyed_number("OUTER")?;
        let material = texture(p, state, context)?;
        match Disc::new(center, normal, outer, inner) {
            Some(d) => state.push(Shape::Disc(d), material),
            None => state.warn(
                p.path,
                token.line,
                "degenerate RING (zero normal or outer radius) skipped".into(),
            ),
        }
    } else if is("PLANE") {
        let center = p.keyed_vector("CENTER")?;
        let normal = p.keyed_vector("NORMAL")?;
        let material = texture(p, state, context)?;
        match Plane::new(center, normal) {
            Some(plane) => state.push(Shape::Plane(plane), material),
            None => state.warn(
                p.path,
                token.line,
                "PLANE with a zero normal skipped".into(),
            ),
        }
    } else if is("TRI") || is("STRI") || is("VCSTRI") {
        let vertices = [
            p.keyed_vector("V0")?,
            p.keyed_vector("V1")?,
            p.keyed_vector("V2")?,
        ];
        let smooth = !is("TRI");
        let normals = if smooth {
            Some([
                p.keyed_vector("N0")?,
                p.keyed_vector("N1")?,
                p.keyed_vector("N2")?,
            ])
        } else {
            None
        };
        let (material, colors) = if is("VCSTRI") {
            let colors = [
                p.keyed_vector("C0")?,
                p.keyed_vector("C1")?,
                p.keyed_vector("C2")?,
            ];
            let mut body = texture_body(p, state, true)?;
            body.vertex_colors = true;
            (state.material(&body), Some(colors))
        } else {
            (texture(p, state, context)?, None)
        };
        add_triangle(
            state, p.path, token.line, vertices, normals, colors, material,
        );
    } else if is("VERTEXARRAY") {
        vertex_array(p, state, token)?;
    } else if is("TEXDEF") {
        if alone {
            return Ok(false);
        }
        let name = p.word("a texture name")?.text.to_string();
        let body = texture_body(p, state, false)?;
        state.named.insert(name, body);
    } else if is("TEXALIAS") {
        if alone {
            return Ok(false);
        }
        let name = p.word("a texture name")?.text.to_string();
        let alias = p.word("the name of the texture it stands for")?;
        let Some(body) = context.named(state, alias.text) else {
            return Err(p.error(
                Some(alias),
                format!(
                    "undefined texture '{}' (no TEXDEF or TEXALIAS of that name before)",
                    alias.text
                ),
            ));
        };
        state.named.insert(name, body);
    } else if is("LIGHT") {
        let center = p.keyed_vector("CENTER")?;
        p.keyed_number("RAD")?;
        let attenuation = attenuation(p)?;
        let color = p.vector("light colour")?;
        let (light, note) = point_light(center, color, attenuation);
        if let Some(note) = note {
            state.warn(p.path, token.line, note);
        }
        state.lights.push(light);
    } else if is("DIRECTIONAL_LIGHT") {
        let direction = p.keyed_vector("DIRECTION")?;
        let color = p.color()?;
        match (-direction).try_normalize() {
            Some(to_light) => state.lights.push(Light {
                kind: LightKind::Directional { to_light },
                color,
                shadows: Shadows::Filtered,
            }),
            None => state.warn(
                p.path,
                token.line,
                "DIRECTIONAL_LIGHT with a zero direction skipped".into(),
            ),
        }
    } else if is("SPOTLIGHT") {
        let center = p.keyed_vector("CENTER")?;
        p.keyed_number("RAD")?;
        let direction = p.keyed_vector("DIRECTION")?;
        let start = p.keyed_number("FALLOFF_START")?;
        let end = p.keyed_number("FALLOFF_END")?;
        let attenuation = attenuation(p)?;
        let color = p.vector("light colour")?;
        if attenuation.is_some() {
            state.warn(
                p.path,
                token.line,
                "spotlight attenuation is not rendered".into(),
            );
        }
        match spot_light(center, direction, start, end, color) {
            Some(light) => state.lights.push(light),
            None => state.warn(
                p.path,
                token.line,
                "SPOTLIGHT with a zero direction skipped".into(),
            ),
        }
    } else if alone
        && (is("BACKGROUND")
            || is("BACKGROUND_GRADIENT")
            || is("FOG")
            || is("CAMERA")
            || is("SHADER_MODE")
            || is("INCLUDE")
            || is("END_SCENE"))
    {
        return Ok(false);
    } else if is("BACKGROUND") {
        state.background = p.vector("background colour")?;
    } else if is("BACKGROUND_GRADIENT") {
        let kind = p.word("SKY_SPHERE or SKY_ORTHO_PLANE")?;
        if !(kind.is("SKY_SPHERE") || kind.is("SKY_ORTHO_PLANE")) {
            return Err(p.error(
                Some(kind),
                format!(
                    "expected SKY_SPHERE or SKY_ORTHO_PLANE, found '{}'",
                    kind.text
                ),
            ));
        }
        if kind.is("SKY_ORTHO_PLANE") {
            state.warn(
                p.path,
                kind.line,
                "SKY_ORTHO_PLANE (a gradient over the ray origins) is rendered as a sky sphere"
                    .into(),
            );
        }
        let up = p.keyed_vector("UPDIR")?;
        let top_value = p.keyed_number("TOPVAL")?;
        let bottom_value = p.keyed_number("BOTTOMVAL")?;
        let top = p.keyed_vector("TOPCOLOR")?;
        let bottom = p.keyed_vector("BOTTOMCOLOR")?;
        state.backdrop = Backdrop::Sky(sky(up, top_value, bottom_value, top, bottom));
    } else if is("FOG") {
        fog(p, state)?;
    } else if is("CAMERA") {
        state.camera = Some(camera(p, token)?);
    } else if is("SHADER_MODE") {
        shader_mode(p, state)?;
    } else if is("INCLUDE") {
        let name = p.word("a file name")?;
        super::include(name.text, state, context).map_err(|e| match e {
            LoadError::File { path, message } => p.error(
                Some(name),
                format!("cannot include {}: {message}", path.display()),
            ),
            other => other,
        })?;
    } else if is("END_SCENE") {
        state.ended = true;
    } else if is("START_CLIPGROUP") || is("END_CLIPGROUP") {
        if is("START_CLIPGROUP") {
            p.keyword("NUMPLANES")?;
            let planes = p.integer("the number of clipping planes", 0, 1 << 16)?;
            for _ in 0..planes * 4 {
                p.number("clipping plane")?;
            }
        }
        state.warn_once(
            p.path,
            token.line,
            "clipping groups (START_CLIPGROUP) are not applied: the objects are drawn whole",
        );
    } else {
        return Err(p.error(
            Some(token),
            format!("unknown object '{t}': expected one of SPHERE, FCYLINDER, CYLINDER, RING, PLANE, TRI, STRI, VCSTRI, VERTEXARRAY, TEXDEF, TEXALIAS, LIGHT, DIRECTIONAL_LIGHT, SPOTLIGHT, BACKGROUND, BACKGROUND_GRADIENT, FOG, CAMERA, SHADER_MODE, INCLUDE, END_SCENE"),
        ));
    }
    Ok(true)
}

fn add_triangle(
    state: &mut State,
    path: &Path,
    line: usize,
    v: [Vec3; 3],
    normals: Option<[Vec3; 3]>,
    colors: Option<[Vec3; 3]>,
    material: u32,
) {
    match Triangle::new(v[0], v[1], v[2]) {
        Some(triangle) => {
            let normals = normals
                .filter(|n| n.iter().all(|n| n.length_squared() > 0.0))
                .map(|n| n.map(|n| n.normalize()));
            match normals {
                // STRI, VCSTRI and vertex arrays: the normals (and colours) go to a table the
                // chunk's smooth triangles share.
                Some(normals) => state.add_smooth(triangle, normals, colors, material),
                // Both at once: the triangle's attributes are packed once.
                None => {
                    let triangle = triangle.with_attributes(TriangleAttributes {
                        colors,
                        ..TriangleAttributes::default()
                    });
                    state.push(Shape::Triangle(triangle), material);
                }
            }
        }
        None => state.warn(path, line, "degenerate triangle skipped".into()),
    }
}

/// `COLOR r g b`, or `ATTENUATION CONSTANT c LINEAR l QUADRATIC q COLOR r g b`: the attenuation
/// where given; the colour's numbers follow.
fn attenuation(p: &mut Parser) -> Result<Option<[f32; 3]>, LoadError> {
    let token = p.lexer.next();
    match token {
        Some(t) if t.is("COLOR") => Ok(None),
        Some(t) if t.is("ATTENUATION") => {
            let k = [
                p.keyed_number("CONSTANT")?,
                p.keyed_number("LINEAR")?,
                p.keyed_number("QUADRATIC")?,
            ];
            p.keyword("COLOR")?;
            Ok(Some(k))
        }
        _ => Err(p.error(
            token,
            format!("expected COLOR or ATTENUATION, found {}", p.found(token)),
        )),
    }
}

/// An object's texture: `TEXTURE` and a body, or the name of a TEXDEF.
fn texture(p: &mut Parser, state: &mut State, context: &Context) -> Result<u32, LoadError> {
    let token = p.lexer.next();
    let Some(t) = token else {
        return Err(p.error(
            None,
            format!(
                "expected TEXTURE or a texture name defined by TEXDEF or TEXALIAS, found {}",
                p.found(None)
            ),
        ));
    };
    if t.is("TEXTURE") {
        let body = texture_body(p, state, false)?;
        return Ok(state.material(&body));
    }
    match context.named(state, t.text) {
        Some(body) => Ok(state.material(&body)),
        None => Err(p.error(
            token,
            format!(
                "expected TEXTURE or a texture name defined by TEXDEF or TEXALIAS, found '{}'",
                t.text
            ),
        )),
    }
}

/// `AMBIENT a DIFFUSE d SPECULAR s OPACITY o [TRANSMODE R3D] [OUTLINE o OUTLINE_WIDTH w]
/// [PHONG PLASTIC|METAL p PHONG_SIZE e] COLOR r g b TEXFUNC n [its parameters]`; a VCSTRI's
/// body ends with `VCST` instead of the colour and texture function.
fn texture_body(
    p: &mut Parser,
    state: &mut State,
    vertex_colored: bool,
) -> Result<Texture, LoadError> {
    let mut body = Texture {
        ambient: p.keyed_number("AMBIENT")?,
        diffuse: p.keyed_number("DIFFUSE")?,
        specular: p.keyed_number("SPECULAR")?,
        opacity: p.keyed_number("OPACITY")?,
        phong: 0.0,
        phong_size: 100.0,
        metal: false,
        color: Vec3::ONE,
        vertex_colors: false,
    };
    let mut next = p.word("COLOR")?;
    if next.is("TRANSMODE") {
        let mode = p.word("a transparency mode (R3D)")?;
        if mode.is("R3D") {
            state.warn_once(
                p.path,
                mode.line,
                "TRANSMODE R3D (Raster3D angle-dependent opacity) is rendered as plain opacity",
            );
        }
        next = p.word("COLOR")?;
    }
    if next.is("OUTLINE") {
        p.number("outline")?;
        p.keyed_number("OUTLINE_WIDTH")?;
        state.warn_once(
            p.path,
            next.line,
            "texture OUTLINE (silhouette darkening) is not rendered",
        );
        next = p.word("COLOR")?;
    }
    if next.is("PHONG") {
        let kind = p.word("PLASTIC or METAL")?;
        body.metal = kind.is("METAL");
        if body.metal {
            state.warn_once(
                p.path,
                kind.line,
                "PHONG METAL highlights are rendered white, as PLASTIC ones",
            );
        }
        body.phong = p.number("phong highlight")?;
        body.phong_size = p.keyed_number("PHONG_SIZE")?;
        next = p.word("COLOR")?;
    }
    if vertex_colored {
        if !next.is("VCST") {
            return Err(p.error(Some(next), format!("expected VCST, found '{}'", next.text)));
        }
        return Ok(body);
    }
    if !next.is("COLOR") {
        return Err(p.error(
            Some(next),
            format!(
                "expected COLOR (or TRANSMODE, OUTLINE, PHONG before it), found '{}'",
                next.text
            ),
        ));
    }
    body.color = p.vector("texture colour")?;
    p.keyword("TEXFUNC")?;
    let function = p.integer("the texture function", 0, 10)?;
    if function != 0 {
        let line = p.lexer.here().0;
        // The image functions name a file first; the others start with CENTER.
        if (7..=10).contains(&function) {
            p.word("an image name")?;
        }
        p.keyed_vector("CENTER")?;
        p.keyed_vector("ROTATE")?;
        p.keyed_vector("SCALE")?;
        if matches!(function, 9 | 10) {
            p.keyed_vector("UAXIS")?;
            p.keyed_vector("VAXIS")?;
        }
        if function == 10 {
            p.keyed_vector("WAXIS")?;
        }
        state.warn_once(
            p.path,
            line,
            "texture functions other than TEXFUNC 0 are rendered in the texture's plain colour",
        );
    }
    Ok(body)
}

/// `VERTEXARRAY NUMVERTS n COORDS ... NORMALS ... [COLORS ...] (TEXTURE body | TRIMESH k ... |
/// TRISTRIP m ...)* END_VERTEXARRAY`.
fn vertex_array(p: &mut Parser, state: &mut State, token: Token) -> Result<(), LoadError> {
    p.keyword("NUMVERTS")?;
    let count = p.integer("the vertex count", 0, MAX_VERTICES as i64)? as usize;
    let read = |p: &mut Parser, what: &str| -> Result<Vec<Vec3>, LoadError> {
        p.keyword(what)?;
        let mut v = Vec::with_capacity(count.min(1 << 24));
        for _ in 0..count {
            v.push(p.vector(what)?);
        }
        Ok(v)
    };
    let coords = read(p, "COORDS")?;
    let normals = read(p, "NORMALS")?;
    let mut colors: Option<Vec<Vec3>> = None;
    let mut body = Texture::DEFAULT;
    let mut material = state.material(&body);
    loop {
        let next = p.word("END_VERTEXARRAY")?;
        if next.is("COLORS") {
            let mut c = Vec::with_capacity(count.min(1 << 24));
            for _ in 0..count {
                c.push(p.vector("COLORS")?);
            }
            colors = Some(c);
        } else if next.is("TEXTURE") {
            body = texture_body(p, state, false)?;
            material = state.material(&body);
        } else if next.is("TRIMESH") || next.is("TRISTRIP") {
            let strip = next.is("TRISTRIP");
            let n = p.integer(
                if strip {
                    "the strip's vertex count"
                } else {
                    "the triangle count"
                },
                0,
                MAX_VERTICES as i64,
            )? as usize;
            let indices = if strip { n } else { 3 * n };
            let mut window = [0usize; 3];
            for k in 0..indices {
                let (line, column) = p.lexer.next_start();
                let i = p.integer("a vertex index", 0, i64::MAX)? as usize;
                if i >= count {
                    return Err(p.error_at(
                        line,
                        column,
                        format!(
                            "vertex index {i} is out of range (the array has {count} vertices)"
                        ),
                    ));
                }
                let triangle = if strip {
                    window = [window[1], window[2], i];
                    // Tachyon's winding: v0 v1 v2, then v2 v1 v3, v2 v3 v4, ...
                    (k >= 2).then(|| {
                        if (k - 2) % 2 == 0 {
                            window
                        } else {
                            [window[1], window[0], window[2]]
                        }
                    })
                } else {
                    window[k % 3] = i;
                    (k % 3 == 2).then_some(window)
                };
                if let Some(t) = triangle {
                    let (m, c) = match &colors {
                        Some(c) => (
                            state.material(&Texture {
                                vertex_colors: true,
                                ..body
                            }),
                            Some(t.map(|i| c[i])),
                        ),
                        None => (material, None),
                    };
                    add_triangle(
                        state,
                        p.path,
                        token.line,
                        t.map(|i| coords[i]),
                        Some(t.map(|i| normals[i])),
                        c,
                        m,
                    );
                }
            }
        } else if next.is("END_VERTEXARRAY") {
            return Ok(());
        } else {
            return Err(p.error(
                Some(next),
                format!(
                    "expected COLORS, TEXTURE, TRIMESH, TRISTRIP or END_VERTEXARRAY, found '{}'",
                    next.text
                ),
            ));
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::format::tachyon::{parse, parse_in_pieces};
    use crate::format::Loaded;
    use crate::shape::Shape;
    use std::path::Path;

    const HEAD: &str = "BEGIN_SCENE\nRESOLUTION 16 12\nCAMERA\n  ZOOM 1 ASPECTRATIO 1 ANTIALIASING 0 RAYDEPTH 3\n  CENTER 0 0 -4 VIEWDIR 0 0 1 UPDIR 0 1 0\nEND_CAMERA\n";
    const FLAT: &str = "AMBIENT 1 DIFFUSE 0 SPECULAR 0 OPACITY 1";

    fn load(body: &str) -> Loaded {
        parse(
            format!("{HEAD}{body}END_SCENE\n").as_bytes(),
            Path::new("t.dat"),
        )
        .unwrap_or_else(|e| panic!("{e}"))
    }

    fn error(body: &str) -> String {
        match parse(
            format!("{HEAD}{body}END_SCENE\n").as_bytes(),
            Path::new("t.dat"),
        ) {
            Ok(_) => panic!("expected an error for {body:?}"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn every_object_kind_and_texture_form() {
        let body = format!(
            "TexDef red {FLAT} Color 1 0 0 TexFunc 0\nTexAlias rouge red\n\
             Sphere Center 0 0 0 Rad 1 red\n\
             FCylinder Base 0 0 0 Apex 0 1 0 Rad 0.1 rouge\n\
             Cylinder Center 0 0 0 Axis 0 1 0 Rad 0.2 red\n\
             Ring Center 0 0 0 Normal 0 0 1 Inner 0.1 Outer 0.5 red\n\
             Plane Center 0 -1 0 Normal 0 1 0 red\n\
             Tri V0 0 0 0 V1 1 0 0 V2 0 1 0 Texture {FLAT} TransMode R3D Phong Metal 0.3 Phong_size 20 Color 0 1 0 TexFunc 0\n\
             STri V0 0 0 0 V1 1 0 0 V2 0 1 0 N0 0 0 1 N1 0 0 1 N2 0 0 1 red\n\
             VCSTri V0 0 0 0 V1 1 0 0 V2 0 1 0 N0 0 0 1 N1 0 0 1 N2 0 0 1 C0 1 0 0 C1 0 1 0 C2 0 0 1 {FLAT} Phong Plastic 0 Phong_size 40 VCST\n\
             Light Center 1 2 3 Rad 0 Color 1 1 1\n\
             Directional_Light Direction 0 -1 0 Color 0.5 0.5 0.5\n\
             SpotLight Center 0 3 0 Rad 0 Direction 0 -1 0 Falloff_Start 10 Falloff_End 20 Color 1 1 1\n\
             Background 0.1 0.2 0.3\nFog Linear Start 1 End 9 Density 1 Color 0 0 0\n"
        );
        let l = load(&body);
        let kinds: Vec<&str> = l
            .scene
            .shapes
            .iter()
            .map(|s| match s {
                Shape::Sphere(_) => "sphere",
                Shape::Cone(c) => {
                    assert!(!c.is_capped());
                    "fcylinder"
                }
                Shape::InfiniteCylinder(_) => "cylinder",
                Shape::Disc(_) => "ring",
                Shape::Plane(_) => "plane",
                Shape::Triangle(t) if t.normals().is_some() => "stri",
                Shape::Triangle(_) => "tri",
                _ => "other",
            })
            .collect();
        assert_eq!(
            kinds,
            [
                "sphere",
                "fcylinder",
                "cylinder",
                "ring",
                "plane",
                "tri",
                "stri",
                "stri"
            ]
        );
        // red (shared by five objects and the alias), the green Tri, the VCSTri's vertex colours.
        assert_eq!(l.scene.materials.len(), 3);
        assert!(l.scene.materials[2].textures.is_some());
        assert_eq!(l.scene.lights.len(), 3);
        assert_eq!(l.scene.background, glam::Vec3::new(0.1, 0.2, 0.3));
        // Warnings once each: TRANSMODE R3D, PHONG METAL.
        assert_eq!(l.warnings.len(), 2, "{:?}", l.warnings);
    }

    #[test]
    fn vertex_arrays_wind_strips_as_tachyon_does() {
        let body = format!(
            "VertexArray Numverts 4\nCoords\n0 0 0\n1 0 0\n0 1 0\n1 1 0\nNormals\n0 0 1\n0 0 1\n0 0 1\n0 0 1\n\
             Texture {FLAT} Color 1 1 1 TexFunc 0\nTriStrip 4\n0 1 2 3\nTriMesh 1\n3 2 1\nEnd_VertexArray\n"
        );
        let l = load(&body);
        let vertices: Vec<_> = l
            .scene
            .shapes
            .iter()
            .map(|s| match s {
                Shape::Triangle(t) => t.vertices(),
                other => panic!("{other:?}"),
            })
            .collect();
        let v = |x: f32, y: f32| glam::Vec3::new(x, y, 0.0);
        // v0 v1 v2, then v2 v1 v3 (Tachyon's order), then the mesh's own.
        assert_eq!(vertices[0], [v(0., 0.), v(1., 0.), v(0., 1.)]);
        assert_eq!(vertices[1], [v(0., 1.), v(1., 0.), v(1., 1.)]);
        assert_eq!(vertices[2], [v(1., 1.), v(0., 1.), v(1., 0.)]);
        let e = error(&format!(
            "VertexArray Numverts 2\nCoords\n0 0 0\n1 0 0\nNormals\n0 0 1\n0 0 1\nTexture {FLAT} Color 1 1 1 TexFunc 0\nTriMesh 1\n0 1 2\nEnd_VertexArray\n"
        ));
        assert!(
            e.contains("t.dat:16:5: vertex index 2 is out of range (the array has 2 vertices)"),
            "{e}"
        );
    }

    #[test]
    fn errors_name_line_column_and_what_was_expected() {
        let e = error("Sphere Center 0 0 zero Rad 1 red\n");
        assert!(
            e.starts_with("t.dat:7:19: expected a number (CENTER), found 'zero'"),
            "{e}"
        );
        assert!(
            e.contains("Sphere Center 0 0 zero Rad 1 red") && e.contains('^'),
            "{e}"
        );
        let e = error("Sphere Center 0 0 0 Radius 1 red\n");
        assert!(
            e.contains("t.dat:7:21: expected RAD, found 'Radius'"),
            "{e}"
        );
        let e = error("Sphere Center 0 0 0 Rad 1 blue\n");
        assert!(e.contains("t.dat:7:27: expected TEXTURE or a texture name defined by TEXDEF or TEXALIAS, found 'blue'"), "{e}");
        let e = error("Box Min 0 0 0 Max 1 1 1 red\n");
        assert!(
            e.contains("t.dat:7:1: unknown object 'Box': expected one of SPHERE"),
            "{e}"
        );
        let e = error(&format!(
            "Sphere Center 0 0 0 Rad 1 Texture {FLAT} Color 1 0 0\n"
        ));
        assert!(
            e.contains("t.dat:8:1: expected TEXFUNC, found 'END_SCENE'"),
            "{e}"
        );
        let e = match parse(b"BEGIN_SCENE\nRESOLUTION 0 10\n", Path::new("t.dat")) {
            Err(e) => e.to_string(),
            Ok(_) => panic!(),
        };
        assert!(
            e.contains("t.dat:2:12: image width must be between 1 and 65536, found 0"),
            "{e}"
        );
        let e = match parse(
            b"BEGIN_SCENE RESOLUTION 4 4\nSphere Center 0 0 0 Rad 1\n",
            Path::new("t.dat"),
        ) {
            Err(e) => e.to_string(),
            Ok(_) => panic!(),
        };
        assert!(
            e.contains("expected TEXTURE or a texture name defined by TEXDEF or TEXALIAS, found the end of the file"),
            "{e}"
        );
        let e = match parse(
            b"BEGIN_SCENE RESOLUTION 4 4\nEND_SCENE\n",
            Path::new("t.dat"),
        ) {
            Err(e) => e.to_string(),
            Ok(_) => panic!(),
        };
        assert!(e.contains("t.dat: no CAMERA"), "{e}");
    }

    #[test]
    fn chunked_streams_equal_the_whole_text_for_every_chunk_size() {
        let body = format!(
            "TexDef red {FLAT} Color 1 0 0 TexFunc 0\n\
             Sphere \n  Center 0 0 0\n  Rad 1\nred\n\
             FCylinder\n  Base 0 0 0\n  Apex 0 1 0\n  Rad 0.1\nTexture\n  {FLAT}\n  Phong Plastic 0.5 Phong_size 40 Color 0 1 0 TexFunc 0\n\n\
             VertexArray  Numverts 3\n\nCoords\n0 0 0\n1 0 0\n0 1 0\n\nNormals\n0 0 1\n0 0 1\n0 0 1\n\nTexture {FLAT} Color 1 1 1 TexFunc 0\n\nTriMesh 1\n0 1 2\n\nEnd_VertexArray\n\
             Sphere Center 1 1 1 Rad 0 red\n"
        );
        let text = format!("{HEAD}{body}END_SCENE\n");
        let look = |l: &Loaded| {
            format!(
                "{:?} {:?} {:?}",
                l.scene.shapes, l.scene.shape_material, l.warnings
            )
        };
        let whole = look(&parse(text.as_bytes(), Path::new("t.dat")).unwrap());
        for chunk in [1usize, 2, 7, 16, 33, 100, 10_000] {
            let l = parse_in_pieces(text.as_bytes(), Path::new("t.dat"), chunk, 1).unwrap();
            assert_eq!(look(&l), whole, "chunks of {chunk}");
        }
        // An object cut short by its chunk's end names what follows it, as the whole text does.
        let bad =
            format!("{HEAD}Sphere Center 0 0 0 Rad 1\nSphere Center 0 0 0 Rad 1 red\nEND_SCENE\n");
        let whole = parse(bad.as_bytes(), Path::new("t.dat"))
            .err()
            .unwrap()
            .to_string();
        assert!(whole.contains("t.dat:8:1: expected TEXTURE or a texture name defined by TEXDEF or TEXALIAS, found 'Sphere'"), "{whole}");
        for chunk in [1usize, 5, 64] {
            let e = parse_in_pieces(bad.as_bytes(), Path::new("t.dat"), chunk, 1)
                .err()
                .unwrap()
                .to_string();
            assert_eq!(e, whole, "chunks of {chunk}");
        }
    }
}
