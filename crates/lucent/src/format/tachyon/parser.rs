//! The Tachyon grammar: the scene header (BEGIN_SCENE, RESOLUTION), CAMERA, SHADER_MODE, lights,
//! background, fog, textures and every object, read from one chunk's words into the [`State`],
//! with errors that name file, line and column and what was expected.

use super::build::{point_light, sky, spot_light, CameraSpec, ProjectionKind, State, Texture};
use super::lexer::{Lexer, Tail, Token};
use super::{LoadError, Location};
use crate::background::{Backdrop, Fog};
use crate::light::{Light, LightKind, Shadows};
use crate::limits::MAX_PIXELS;
use crate::shape::{Cone, Disc, InfiniteCylinder, Plane, Shape, Sphere, Triangle};
use glam::Vec3;
use std::path::Path;

/// Larger images than this many pixels on a side are refused as absurd.
pub const MAX_RESOLUTION: u32 = 65_536;

/// More vertices than this in one vertex array are refused as absurd.
const MAX_VERTICES: u64 = 1 << 31;

/// The object keywords a line may start with where a chunk of the stream may be cut: each begins
/// an object at the top level and never appears inside one.
pub(super) const CUT_KEYWORDS: [&str; 15] = [
    "SPHERE",
    "FCYLINDER",
    "CYLINDER",
    "RING",
    "TRI",
    "STRI",
    "VCSTRI",
    "PLANE",
    "VERTEXARRAY",
    "TEXDEF",
    "TEXALIAS",
    "LIGHT",
    "DIRECTIONAL_LIGHT",
    "SPOTLIGHT",
    "END_SCENE",
];

/// What a file may include: the includer's directory, and how deep includes go.
pub(super) struct Context<'a> {
    pub(super) path: &'a Path,
    pub(super) depth: usize,
}

/// One chunk's reader.
pub(super) struct Parser<'a> {
    pub(super) lexer: Lexer<'a>,
    pub(super) path: &'a Path,
}

impl<'a> Parser<'a> {
    pub(super) fn new(
        text: &'a str,
        first_line: usize,
        tail: Option<&'a Tail>,
        path: &'a Path,
    ) -> Self {
        Parser {
            lexer: Lexer::new(text, first_line, tail),
            path,
        }
    }

    fn error_at(&self, line: usize, column: usize, message: String) -> LoadError {
        LoadError::At {
            location: Location {
                path: self.path.to_path_buf(),
                line,
                column,
                text: self.lexer.line_text(line).to_string(),
            },
            message,
        }
    }

    /// An error at `token`, or where the chunk ends when there is none.
    pub(super) fn error(&self, token: Option<Token>, message: String) -> LoadError {
        match (token, self.lexer.tail) {
            (Some(t), _) => self.error_at(t.line, t.column, message),
            (None, Some(tail)) => self.error_at(tail.line, tail.column, message),
            (None, None) => {
                let (line, column) = self.lexer.end();
                self.error_at(line, column, message)
            }
        }
    }

    fn found(&self, token: Option<Token>) -> String {
        match (token, self.lexer.tail) {
            (Some(t), _) => format!("'{}'", t.text),
            (None, Some(tail)) => format!("'{}'", tail.token),
            (None, None) => "the end of the file".into(),
        }
    }

    /// The keyword `upper` (in any case).
    #[inline]
    pub(super) fn keyword(&mut self, upper: &str) -> Result<Token<'a>, LoadError> {
        let token = self.lexer.next();
        match token {
            Some(t) if t.is(upper) => Ok(t),
            _ => Err(self.error(
                token,
                format!("expected {upper}, found {}", self.found(token)),
            )),
        }
    }

    /// Any word (a name, a mode).
    pub(super) fn word(&mut self, what: &str) -> Result<Token<'a>, LoadError> {
        let token = self.lexer.next();
        token
            .ok_or_else(|| self.error(None, format!("expected {what}, found {}", self.found(None))))
    }

    #[inline]
    pub(super) fn number(&mut self, what: &str) -> Result<f32, LoadError> {
        if let Some(v) = self.lexer.fast_number() {
            return Ok(v);
        }
        let token = self.lexer.next();
        if let Some(v) = token.and_then(|t| crate::format::number::parse_f32(t.text)) {
            if v.is_finite() {
                return Ok(v);
            }
            return Err(self.error(
                token,
                format!(
                    "expected a finite number ({what}), found {}",
                    self.found(token)
                ),
            ));
        }
        Err(self.error(
            token,
            format!("expected a number ({what}), found {}", self.found(token)),
        ))
    }

    #[inline]
    pub(super) fn vector(&mut self, what: &str) -> Result<Vec3, LoadError> {
        Ok(Vec3::new(
            self.number(what)?,
            self.number(what)?,
            self.number(what)?,
        ))
    }

    /// `KEYWORD x y z`.
    #[inline]
    fn keyed_vector(&mut self, upper: &str) -> Result<Vec3, LoadError> {
        self.keyword(upper)?;
        self.vector(upper)
    }

    #[inline]
    fn keyed_number(&mut self, upper: &str) -> Result<f32, LoadError> {
        self.keyword(upper)?;
        self.number(upper)
    }

    /// A whole number between `min` and `max`.
    #[inline]
    pub(super) fn integer(&mut self, what: &str, min: i64, max: i64) -> Result<i64, LoadError> {
        let (value, token) = match self.lexer.fast_integer() {
            Some(v) => (Some(v), None),
            None => {
                let token = self.lexer.next();
                (token.and_then(|t| t.text.parse::<i64>().ok()), token)
            }
        };
        match value {
            Some(v) if (min..=max).contains(&v) => Ok(v),
            Some(v) => {
                let (line, column) = self.lexer.here();
                Err(self.error_at(
                    line,
                    column.saturating_sub(v.to_string().len()),
                    format!("{what} must be between {min} and {max}, found {v}"),
                ))
            }
            None => Err(self.error(
                token,
                format!(
                    "expected a whole number ({what}), found {}",
                    self.found(token)
                ),
            )),
        }
    }

    fn color(&mut self) -> Result<Vec3, LoadError> {
        self.keyed_vector("COLOR")
    }
}

/// Parses one chunk into `state`: the header until BEGIN_SCENE, then objects until END_SCENE.
pub(super) fn parse_chunk(
    p: &mut Parser,
    state: &mut State,
    context: &Context,
) -> Result<(), LoadError> {
    while let Some(token) = p.lexer.next() {
        if state.ended {
            state.warn_once(p.path, token.line, "text after END_SCENE ignored");
            continue;
        }
        if !state.begun {
            if !token.is("BEGIN_SCENE") {
                return Err(p.error(
                    Some(token),
                    format!("expected BEGIN_SCENE, found '{}'", token.text),
                ));
            }
            state.begun = true;
            p.keyword("RESOLUTION")?;
            let at = p.lexer.peek();
            let w = p.integer("image width", 1, MAX_RESOLUTION as i64)? as u32;
            let h = p.integer("image height", 1, MAX_RESOLUTION as i64)? as u32;
            if w as u64 * h as u64 > MAX_PIXELS {
                return Err(p.error(
                    at,
                    format!("resolution {w} x {h} is too large (at most {MAX_PIXELS} pixels)"),
                ));
            }
            state.resolution = Some((w, h));
            continue;
        }
        object(p, state, token, context)?;
    }
    Ok(())
}

/// One top-level object or declaration, its keyword already read.
fn object(
    p: &mut Parser,
    state: &mut State,
    token: Token,
    context: &Context,
) -> Result<(), LoadError> {
    let t = token.text;
    let is = |k: &str| t.eq_ignore_ascii_case(k);
    if is("SPHERE") {
        let center = p.keyed_vector("CENTER")?;
        let radius = p.keyed_number("RAD")?;
        let material = texture(p, state)?;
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
        let material = texture(p, state)?;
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
        let material = texture(p, state)?;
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
        let material = texture(p, state)?;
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
        let material = texture(p, state)?;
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
        let material = if is("VCSTRI") {
            let colors = [
                p.keyed_vector("C0")?,
                p.keyed_vector("C1")?,
                p.keyed_vector("C2")?,
            ];
            let mut body = texture_body(p, state, true)?;
            body.color = (colors[0] + colors[1] + colors[2]) / 3.0;
            state.warn_once(p.path, token.line, "per-vertex colours (VCSTRI, vertex array Colors) are rendered as each triangle's mean colour");
            state.material(&body)
        } else {
            texture(p, state)?
        };
        add_triangle(state, p.path, token.line, vertices, normals, material);
    } else if is("VERTEXARRAY") {
        vertex_array(p, state, token)?;
    } else if is("TEXDEF") {
        let name = p.word("a texture name")?.text.to_string();
        let body = texture_body(p, state, false)?;
        state.named.insert(name, body);
    } else if is("TEXALIAS") {
        let name = p.word("a texture name")?.text.to_string();
        let alias = p.word("the name of the texture it stands for")?;
        let Some(&body) = state.named.get(alias.text) else {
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
    Ok(())
}

fn add_triangle(
    state: &mut State,
    path: &Path,
    line: usize,
    v: [Vec3; 3],
    normals: Option<[Vec3; 3]>,
    material: u32,
) {
    match Triangle::new(v[0], v[1], v[2]) {
        Some(triangle) => {
            let triangle = match normals {
                Some(n) if n.iter().all(|n| n.length_squared() > 0.0) => {
                    triangle.with_normals(n.map(|n| n.normalize()))
                }
                _ => triangle,
            };
            state.push(Shape::Triangle(triangle), material);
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
fn texture(p: &mut Parser, state: &mut State) -> Result<u32, LoadError> {
    let token = p.lexer.next();
    let Some(t) = token else {
        return Err(p.error(
            None,
            format!(
                "expected TEXTURE or a texture name, found {}",
                p.found(None)
            ),
        ));
    };
    if t.is("TEXTURE") {
        let body = texture_body(p, state, false)?;
        return Ok(state.material(&body));
    }
    match state.named.get(t.text) {
        Some(&body) => Ok(state.material(&body)),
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
        if matches!(function, 7 | 8 | 9 | 10) {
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

fn camera(p: &mut Parser, token: Token) -> Result<CameraSpec, LoadError> {
    let mut first = p.word("PROJECTION or ZOOM")?;
    let mut projection = ProjectionKind::Perspective;
    if first.is("PROJECTION") {
        let kind = p.word("a projection")?;
        if kind.is("PERSPECTIVE") {
        } else if kind.is("ORTHOGRAPHIC") {
            projection = ProjectionKind::Orthographic;
        } else if kind.is("PERSPECTIVE_DOF") {
            let focal = p.word("FOCALLENGTH")?;
            if !(focal.is("FOCALLENGTH") || focal.is("FOCALDIST")) {
                return Err(p.error(
                    Some(focal),
                    format!("expected FOCALLENGTH, found '{}'", focal.text),
                ));
            }
            let focal_length = p.number("focal length")?;
            let aperture = p.keyed_number("APERTURE")?;
            projection = ProjectionKind::DepthOfField {
                focal_length,
                aperture,
            };
        } else {
            return Err(p.error(
                Some(kind),
                format!(
                    "expected PERSPECTIVE, ORTHOGRAPHIC or PERSPECTIVE_DOF, found '{}'",
                    kind.text
                ),
            ));
        }
        first = p.word("ZOOM")?;
    }
    if !first.is("ZOOM") {
        return Err(p.error(
            Some(first),
            format!("expected ZOOM, found '{}'", first.text),
        ));
    }
    let zoom = p.number("zoom")?;
    let aspect_ratio = p.keyed_number("ASPECTRATIO")?;
    p.keyword("ANTIALIASING")?;
    let antialiasing = p.integer("antialiasing samples", 0, 1 << 16)? as u32;
    p.keyword("RAYDEPTH")?;
    let ray_depth = p.integer("ray depth", 0, 1 << 16)? as u32;
    let center = p.keyed_vector("CENTER")?;
    let view_direction = p.keyed_vector("VIEWDIR")?;
    let up = p.keyed_vector("UPDIR")?;
    let end = p.word("END_CAMERA")?;
    if end.is("FRUSTUM") {
        return Err(p.error(
            Some(end),
            "a CAMERA FRUSTUM is not supported: expected END_CAMERA".into(),
        ));
    }
    if !end.is("END_CAMERA") {
        return Err(p.error(
            Some(end),
            format!("expected END_CAMERA, found '{}'", end.text),
        ));
    }
    Ok(CameraSpec {
        projection,
        zoom,
        aspect_ratio,
        antialiasing,
        ray_depth,
        center,
        view_direction,
        up,
        line: token.line,
    })
}

/// `SHADER_MODE FULL|MEDIUM|LOW|LOWEST` and its options up to `END_SHADER_MODE`.
fn shader_mode(p: &mut Parser, state: &mut State) -> Result<(), LoadError> {
    let mode = p.word("FULL, MEDIUM, LOW or LOWEST")?;
    state.shadows = if mode.is("FULL") {
        Shadows::Filtered
    } else if mode.is("MEDIUM") || mode.is("LOW") || mode.is("LOWEST") {
        Shadows::None
    } else {
        return Err(p.error(
            Some(mode),
            format!(
                "expected FULL, MEDIUM, LOW or LOWEST, found '{}'",
                mode.text
            ),
        ));
    };
    loop {
        let option = p.word("END_SHADER_MODE")?;
        if option.is("END_SHADER_MODE") {
            return Ok(());
        } else if option.is("SHADOW_FILTER_ON") || option.is("TRANS_ORIG") {
        } else if option.is("SHADOW_FILTER_OFF") {
            state.warn_once(
                p.path,
                option.line,
                "SHADOW_FILTER_OFF: transparent surfaces still filter shadows",
            );
        } else if option.is("TRANS_MAX_SURFACES") {
            p.integer("the number of transparent surfaces", 0, i64::MAX)?;
            state.warn_once(p.path, option.line, "TRANS_MAX_SURFACES is not applied");
        } else if option.is("TRANS_RASTER3D") || option.is("TRANS_VMD") {
            state.warn_once(
                p.path,
                option.line,
                "TRANS_VMD and TRANS_RASTER3D transparency modes are rendered as plain opacity",
            );
        } else if option.is("FOG_VMD") {
            state.warn_once(
                p.path,
                option.line,
                "FOG_VMD (fog by depth along the view) is rendered as fog by distance from the eye",
            );
        } else if option.is("AMBIENT_OCCLUSION") {
            let color = p.keyed_vector("AMBIENT_COLOR")?;
            let rescale = p.keyed_number("RESCALE_DIRECT")?;
            p.keyword("SAMPLES")?;
            let samples = p.integer("ambient occlusion samples", 0, 1 << 20)? as u32;
            state.occlusion = Some((color, rescale, samples));
        } else {
            return Err(p.error(Some(option), format!("unknown shader mode option '{}': expected END_SHADER_MODE, SHADOW_FILTER_ON, SHADOW_FILTER_OFF, TRANS_MAX_SURFACES, TRANS_ORIG, TRANS_RASTER3D, TRANS_VMD, FOG_VMD or AMBIENT_OCCLUSION", option.text)));
        }
    }
}

/// `FOG LINEAR|EXP|EXP2|OFF START s END e DENSITY d COLOR r g b`.
fn fog(p: &mut Parser, state: &mut State) -> Result<(), LoadError> {
    let mode = p.word("LINEAR, EXP, EXP2 or OFF")?;
    if !(mode.is("LINEAR") || mode.is("EXP") || mode.is("EXP2") || mode.is("OFF")) {
        return Err(p.error(
            Some(mode),
            format!("expected LINEAR, EXP, EXP2 or OFF, found '{}'", mode.text),
        ));
    }
    let start = p.keyed_number("START")?;
    let end = p.keyed_number("END")?;
    let density = p.keyed_number("DENSITY")?;
    let color = p.color()?;
    state.fog = if mode.is("LINEAR") {
        if end > start {
            Fog::Linear { color, start, end }
        } else {
            state.warn(
                p.path,
                mode.line,
                format!("linear fog with END {end} not beyond START {start} ignored"),
            );
            Fog::None
        }
    } else if mode.is("OFF") || density <= 0.0 {
        Fog::None
    } else {
        if mode.is("EXP2") {
            state.warn(
                p.path,
                mode.line,
                "EXP2 fog exp(-(d t)^2) is rendered as EXP fog exp(-d t)".into(),
            );
        }
        Fog::Exponential {
            color,
            distance: 1.0 / density,
        }
    };
    Ok(())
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
            state.warn_once(p.path, next.line, "per-vertex colours (VCSTRI, vertex array Colors) are rendered as each triangle's mean colour");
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
                let at = p.lexer.peek();
                let i = p.integer("a vertex index", 0, i64::MAX)? as usize;
                if i >= count {
                    return Err(p.error(
                        at,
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
                    let m = match &colors {
                        Some(c) => state.material(&Texture {
                            color: (c[t[0]] + c[t[1]] + c[t[2]]) / 3.0,
                            ..body
                        }),
                        None => material,
                    };
                    add_triangle(
                        state,
                        p.path,
                        token.line,
                        t.map(|i| coords[i]),
                        Some(t.map(|i| normals[i])),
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
