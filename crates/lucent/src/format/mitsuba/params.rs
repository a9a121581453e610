//! A plugin element's parameters (`<float name=.. value=..>`, `<rgb>`, `<point>`, `<transform>`,
//! nested or referenced objects) read by name and type. Every parameter must be read: one left
//! over is an error naming it and its line:column, never silently ignored.

use super::transform;
use super::xml::{Element, Source};
use crate::format::LoadError;
use glam::{Affine3A, Vec3};
use std::cell::{Cell, RefCell};
use std::collections::HashMap;
use std::sync::Arc;

/// Everything a reader needs besides the element: the file (for errors), the `id`s, and the
/// bitmaps read so far as written (for `lucent convert`).
pub struct Context<'a> {
    pub source: &'a Source,
    pub ids: HashMap<String, &'a Element>,
    pub bitmaps: RefCell<Vec<Bitmap>>,
}

/// A `<texture type="bitmap">` as written: the decoded image (which names the resolved path),
/// the file name as written in the XML and whether it was `raw` (not decoded from sRGB).
pub struct Bitmap {
    pub image: Arc<crate::texture::image::TextureImage>,
    pub written: String,
    pub raw: bool,
}

impl<'a> Context<'a> {
    /// Indexes every element with an `id` in the tree; a repeated id is an error.
    pub fn new(source: &'a Source, root: &'a Element) -> Result<Context<'a>, LoadError> {
        let mut ids = HashMap::new();
        let mut stack = vec![root];
        while let Some(element) = stack.pop() {
            if element.tag != "ref" {
                if let Some(id) = element.attribute("id") {
                    if ids.insert(id.to_string(), element).is_some() {
                        return Err(source.error(element, format!("id '{id}' is used twice")));
                    }
                }
            }
            stack.extend(element.children.iter());
        }
        Ok(Context {
            source,
            ids,
            bitmaps: RefCell::default(),
        })
    }

    pub fn error(&self, element: &Element, message: impl Into<String>) -> LoadError {
        self.source.error(element, message)
    }

    /// `<ref id=..>` followed to the element it names; other elements as they are.
    pub fn resolve(&self, element: &'a Element) -> Result<&'a Element, LoadError> {
        if element.tag != "ref" {
            return Ok(element);
        }
        let Some(id) = element.attribute("id") else {
            return Err(self.error(element, "<ref> needs id=\"..\""));
        };
        self.ids.get(id).copied().ok_or_else(|| {
            self.error(
                element,
                format!("<ref id=\"{id}\">: no element has this id"),
            )
        })
    }
}

/// A parameter's value as written.
#[derive(Clone, Debug)]
pub enum Value<'a> {
    Float(f32),
    Integer(i64),
    Boolean(bool),
    String(String),
    /// `<rgb>` or a constant `<spectrum>`.
    Color(Vec3),
    /// `<point>` or `<vector>`.
    Vector(Vec3),
    Transform(Affine3A),
    /// A named nested object (`<texture name="reflectance">`) or `<ref name=.. id=..>`, resolved.
    Object(&'a Element),
}

struct Parameter<'a> {
    name: String,
    value: Value<'a>,
    element: &'a Element,
    used: Cell<bool>,
}

/// The objects a plugin element contains, unnamed (a shape's `<bsdf>`, a sensor's `<film>`).
pub struct Child<'a> {
    /// The element written (a `<ref>` or the object itself), for positions.
    pub written: &'a Element,
    /// The object, a `<ref>` followed.
    pub element: &'a Element,
    used: Cell<bool>,
}

/// One plugin element's parameters and children.
pub struct Plugin<'c, 'a> {
    pub element: &'a Element,
    pub context: &'c Context<'a>,
    parameters: Vec<Parameter<'a>>,
    children: Vec<Child<'a>>,
}

const OBJECT_TAGS: [&str; 10] = [
    "bsdf",
    "texture",
    "emitter",
    "shape",
    "film",
    "sampler",
    "rfilter",
    "ref",
    "sensor",
    "integrator",
];

impl<'c, 'a> Plugin<'c, 'a> {
    pub fn new(element: &'a Element, context: &'c Context<'a>) -> Result<Self, LoadError> {
        let mut parameters = Vec::new();
        let mut children = Vec::new();
        for child in &element.children {
            let tag = child.tag.as_str();
            let name = child.attribute("name");
            if OBJECT_TAGS.contains(&tag) {
                let resolved = context.resolve(child)?;
                match name {
                    Some(name) => parameters.push(Parameter {
                        name: name.to_string(),
                        value: Value::Object(resolved),
                        element: child,
                        used: Cell::new(false),
                    }),
                    None => children.push(Child {
                        written: child,
                        element: resolved,
                        used: Cell::new(false),
                    }),
                }
                continue;
            }
            let Some(name) = name else {
                return Err(context.error(
                    child,
                    format!("<{tag}> inside <{}> needs name=\"..\"", element.tag),
                ));
            };
            let value = value_of(child, context)?;
            if parameters.iter().any(|p: &Parameter| p.name == name) {
                return Err(context.error(child, format!("parameter '{name}' is given twice")));
            }
            parameters.push(Parameter {
                name: name.to_string(),
                value,
                element: child,
                used: Cell::new(false),
            });
        }
        Ok(Plugin {
            element,
            context,
            parameters,
            children,
        })
    }

    /// A plugin without parameters, for the scene element (whose children are read one by one).
    pub fn empty(element: &'a Element, context: &'c Context<'a>) -> Self {
        Plugin {
            element,
            context,
            parameters: Vec::new(),
            children: Vec::new(),
        }
    }

    /// `<bsdf type="diffuse">` for messages.
    pub fn describe(&self) -> String {
        describe(self.element)
    }

    pub fn error(&self, message: impl Into<String>) -> LoadError {
        self.context.error(self.element, message)
    }

    /// The parameter and the element that gave it, marked as read.
    pub fn get(&self, name: &str) -> Option<(&Value<'a>, &'a Element)> {
        let parameter = self.parameters.iter().find(|p| p.name == name)?;
        parameter.used.set(true);
        Some((&parameter.value, parameter.element))
    }

    fn wrong_type(&self, name: &str, element: &Element, expected: &str) -> LoadError {
        self.context.error(
            element,
            format!("{}: '{name}' must be {expected}", self.describe()),
        )
    }

    pub fn float_opt(&self, name: &str) -> Result<Option<f32>, LoadError> {
        match self.get(name) {
            None => Ok(None),
            Some((Value::Float(v), _)) => Ok(Some(*v)),
            Some((Value::Integer(v), _)) => Ok(Some(*v as f32)),
            Some((_, e)) => Err(self.wrong_type(name, e, "a <float>")),
        }
    }

    pub fn float(&self, name: &str, default: f32) -> Result<f32, LoadError> {
        Ok(self.float_opt(name)?.unwrap_or(default))
    }

    pub fn integer(&self, name: &str, default: i64) -> Result<i64, LoadError> {
        match self.get(name) {
            None => Ok(default),
            Some((Value::Integer(v), _)) => Ok(*v),
            Some((_, e)) => Err(self.wrong_type(name, e, "an <integer>")),
        }
    }

    pub fn boolean(&self, name: &str, default: bool) -> Result<bool, LoadError> {
        match self.get(name) {
            None => Ok(default),
            Some((Value::Boolean(v), _)) => Ok(*v),
            Some((_, e)) => Err(self.wrong_type(name, e, "a <boolean>")),
        }
    }

    pub fn string_opt(&self, name: &str) -> Result<Option<(String, &'a Element)>, LoadError> {
        match self.get(name) {
            None => Ok(None),
            Some((Value::String(v), e)) => Ok(Some((v.clone(), e))),
            Some((_, e)) => Err(self.wrong_type(name, e, "a <string>")),
        }
    }

    /// A point or vector (`<point>`, `<vector>`).
    pub fn vector_opt(&self, name: &str) -> Result<Option<Vec3>, LoadError> {
        match self.get(name) {
            None => Ok(None),
            Some((Value::Vector(v), _)) => Ok(Some(*v)),
            Some((_, e)) => Err(self.wrong_type(name, e, "a <point> or <vector>")),
        }
    }

    /// A constant colour: `<rgb>`, a constant `<spectrum>` or a `<float>` (grey).
    pub fn color_opt(&self, name: &str) -> Result<Option<Vec3>, LoadError> {
        match self.get(name) {
            None => Ok(None),
            Some((Value::Color(v), _)) => Ok(Some(*v)),
            Some((Value::Float(v), _)) => Ok(Some(Vec3::splat(*v))),
            Some((Value::Integer(v), _)) => Ok(Some(Vec3::splat(*v as f32))),
            Some((_, e)) => Err(self.wrong_type(name, e, "an <rgb> or constant <spectrum>")),
        }
    }

    pub fn transform(&self, name: &str) -> Result<Affine3A, LoadError> {
        match self.get(name) {
            None => Ok(Affine3A::IDENTITY),
            Some((Value::Transform(t), _)) => Ok(*t),
            Some((_, e)) => Err(self.wrong_type(name, e, "a <transform>")),
        }
    }

    /// The unnamed children with this tag, marked as read.
    pub fn children(&self, tag: &str) -> Vec<&Child<'a>> {
        self.children
            .iter()
            .filter(|c| c.element.tag == tag)
            .inspect(|c| c.used.set(true))
            .collect()
    }

    /// At most one unnamed child with this tag.
    pub fn child(&self, tag: &str) -> Result<Option<&Child<'a>>, LoadError> {
        let found = self.children(tag);
        match found.as_slice() {
            [] => Ok(None),
            [one] => Ok(Some(one)),
            [_, second, ..] => Err(self.context.error(
                second.written,
                format!("{} takes one <{tag}>, found a second", self.describe()),
            )),
        }
    }

    /// Errors for the first parameter or child nobody read.
    pub fn finish(&self) -> Result<(), LoadError> {
        if let Some(p) = self.parameters.iter().find(|p| !p.used.get()) {
            return Err(self.context.error(
                p.element,
                format!(
                    "{} has no parameter '{}' that lucent reads (see docs/mitsuba.md)",
                    self.describe(),
                    p.name
                ),
            ));
        }
        if let Some(c) = self.children.iter().find(|c| !c.used.get()) {
            return Err(self.context.error(
                c.written,
                format!(
                    "{} inside {} is not supported (see docs/mitsuba.md)",
                    describe(c.element),
                    self.describe()
                ),
            ));
        }
        Ok(())
    }
}

/// `<tag type="kind">`, or `<tag>`.
pub fn describe(element: &Element) -> String {
    match element.attribute("type") {
        Some(kind) => format!("<{} type=\"{kind}\">", element.tag),
        None => format!("<{}>", element.tag),
    }
}

/// The `value` attribute of a property element (or its x/y/z for points).
fn value_of<'a>(element: &'a Element, context: &Context<'a>) -> Result<Value<'a>, LoadError> {
    let tag = element.tag.as_str();
    let text = element.attribute("value");
    let need = || text.ok_or_else(|| context.error(element, format!("<{tag}> needs value=\"..\"")));
    let value = match tag {
        "float" => Value::Float(number(need()?, element, context)?),
        "integer" => {
            let t = need()?;
            Value::Integer(
                t.trim().parse::<i64>().map_err(|_| {
                    context.error(element, format!("expected an integer, got '{t}'"))
                })?,
            )
        }
        "boolean" => match need()?.trim() {
            "true" | "1" => Value::Boolean(true),
            "false" | "0" => Value::Boolean(false),
            other => {
                return Err(context.error(element, format!("expected true or false, got '{other}'")))
            }
        },
        "string" => Value::String(need()?.to_string()),
        "rgb" => Value::Color(color(need()?, element, context)?),
        "spectrum" => {
            let t = need()?;
            let constant = !t.contains(':');
            let values = if constant {
                numbers(t, element, context)?
            } else {
                Vec::new()
            };
            if values.len() != 1 {
                return Err(context.error(
                    element,
                    "only a constant <spectrum value=\"x\"/> is supported (lucent renders RGB): write <rgb>",
                ));
            }
            Value::Color(Vec3::splat(values[0]))
        }
        "point" | "vector" => Value::Vector(vector(element, context)?),
        "transform" => Value::Transform(transform::parse(element, context)?),
        _ => {
            return Err(context.error(
                element,
                format!("unknown element <{tag}> (see docs/mitsuba.md for what lucent reads)"),
            ))
        }
    };
    if tag != "transform" {
        check_attributes(element, &["name", "value", "x", "y", "z"], context)?;
    }
    Ok(value)
}

/// Errors for an attribute not in `allowed`.
pub fn check_attributes(
    element: &Element,
    allowed: &[&str],
    context: &Context,
) -> Result<(), LoadError> {
    match element
        .attributes
        .iter()
        .find(|(n, _)| !allowed.contains(&n.as_str()))
    {
        Some((name, _)) => Err(context.error(
            element,
            format!("<{}> has no attribute '{name}'", element.tag),
        )),
        None => Ok(()),
    }
}

/// A finite number.
pub fn number(text: &str, element: &Element, context: &Context) -> Result<f32, LoadError> {
    match text.trim().parse::<f32>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(context.error(element, format!("expected a number, got '{text}'"))),
    }
}

/// Numbers separated by commas and/or spaces.
pub fn numbers(text: &str, element: &Element, context: &Context) -> Result<Vec<f32>, LoadError> {
    text.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|t| !t.is_empty())
        .map(|t| number(t, element, context))
        .collect()
}

/// Three numbers, or one for all three (grey).
fn color(text: &str, element: &Element, context: &Context) -> Result<Vec3, LoadError> {
    match numbers(text, element, context)?.as_slice() {
        [v] => Ok(Vec3::splat(*v)),
        [r, g, b] => Ok(Vec3::new(*r, *g, *b)),
        _ => Err(context.error(element, format!("expected 1 or 3 numbers, got '{text}'"))),
    }
}

/// `value="x, y, z"` or `x=".." y=".." z=".."` (missing ones 0).
pub fn vector(element: &Element, context: &Context) -> Result<Vec3, LoadError> {
    if let Some(text) = element.attribute("value") {
        return match numbers(text, element, context)?.as_slice() {
            [x, y, z] => Ok(Vec3::new(*x, *y, *z)),
            [v] => Ok(Vec3::splat(*v)),
            _ => Err(context.error(element, format!("expected 3 numbers, got '{text}'"))),
        };
    }
    let axis = |name: &str| {
        element
            .attribute(name)
            .map_or(Ok(0.0), |t| number(t, element, context))
    };
    Ok(Vec3::new(axis("x")?, axis("y")?, axis("z")?))
}

#[cfg(test)]
mod tests {
    use super::super::xml;
    use super::*;
    use std::path::Path;

    fn with_plugin(
        text: &str,
        check: impl FnOnce(&Plugin) -> Result<(), LoadError>,
    ) -> Result<(), LoadError> {
        let source = Source::new(Path::new("p.xml"), text);
        let root = xml::parse(text, &source, &[])?;
        let context = Context::new(&source, &root)?;
        let plugin = Plugin::new(&root, &context)?;
        check(&plugin)
    }

    #[test]
    fn typed_lookup_reads_each_kind() {
        let text = r#"<bsdf type="x"><float name="f" value="0.25"/><integer name="i" value="3"/>
            <boolean name="b" value="true"/><string name="s" value="ggx"/>
            <rgb name="c" value="0.1, 0.2 0.3"/><spectrum name="g" value="0.5"/>
            <point name="p" x="1" z="2"/><vector name="v" value="1 2 3"/></bsdf>"#;
        with_plugin(text, |p| {
            assert_eq!(p.float("f", 0.0)?, 0.25);
            assert_eq!(p.integer("i", 0)?, 3);
            assert!(p.boolean("b", false)?);
            assert_eq!(p.string_opt("s")?.map(|s| s.0), Some("ggx".to_string()));
            assert_eq!(p.color_opt("c")?, Some(Vec3::new(0.1, 0.2, 0.3)));
            assert_eq!(p.color_opt("g")?, Some(Vec3::splat(0.5)));
            assert_eq!(p.vector_opt("p")?, Some(Vec3::new(1.0, 0.0, 2.0)));
            assert_eq!(p.vector_opt("v")?, Some(Vec3::new(1.0, 2.0, 3.0)));
            assert_eq!(p.float("missing", 7.0)?, 7.0);
            p.finish()
        })
        .unwrap();
    }

    #[test]
    fn unread_parameter_and_bad_number_are_errors_with_position() {
        let e = with_plugin(
            "<bsdf type=\"diffuse\">\n <float name=\"shiny\" value=\"1\"/></bsdf>",
            |p| p.finish(),
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .starts_with("p.xml:2:2: <bsdf type=\"diffuse\"> has no parameter 'shiny'"),
            "{e}"
        );
        let e = with_plugin("<bsdf>\n<float name=\"a\" value=\"1.2.3\"/></bsdf>", |_| {
            Ok(())
        })
        .unwrap_err();
        assert!(
            e.to_string()
                .starts_with("p.xml:2:1: expected a number, got '1.2.3'"),
            "{e}"
        );
        let e = with_plugin(
            "<bsdf><spectrum name=\"a\" value=\"400:0.1, 700:0.5\"/></bsdf>",
            |_| Ok(()),
        );
        assert!(e.is_err());
    }
}
