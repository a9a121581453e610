//! Objects: one shape key (the shape registry, [`shape_kinds`]), plus optional `material`,
//! `transform` and `clip`. A new shape kind is one row of the registry and one variant of
//! [`ShapeSpec`] (and its building in `super::super::shapes`).

use super::super::values::{Direction, Located, Number, Positive, Vector};
use super::materials::MaterialRef;
use super::one_kind::{self, schema_of, Kind, MapKind, Mapping, NoMap};
use super::shapes::{
    BoxSpec, ConeSpec, CylinderSpec, DiscSpec, HeightFieldSpec, InfiniteConeSpec,
    InfiniteCylinderSpec, IsosurfaceSpec, MeshSpec, PlaneSpec, PolygonSpec, QuadricSpec,
    SphereSpec, TorusSpec,
};
use super::transform::TransformStep;
use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde::de::{self, value::MapAccessDeserializer, value::SeqAccessDeserializer, Deserializer};
use serde::Deserialize;
use std::borrow::Cow;
use std::fmt;

/// What an object's shape key gives.
#[derive(Clone, Debug)]
pub enum ShapeSpec {
    Sphere(SphereSpec),
    Box(BoxSpec),
    Cylinder(CylinderSpec),
    Cone(ConeSpec),
    Disc(DiscSpec),
    Plane(PlaneSpec),
    Polygon(PolygonSpec),
    Triangle(PolygonSpec),
    Mesh(Box<MeshSpec>),
    Torus(TorusSpec),
    Quadric(QuadricSpec),
    InfiniteCylinder(InfiniteCylinderSpec),
    InfiniteCone(InfiniteConeSpec),
    Group(Vec<Located<ObjectSpec>>),
    Instance(Located<String>),
    HeightField(Box<HeightFieldSpec>),
    Isosurface(Box<IsosurfaceSpec>),
    Union(Vec<Located<ObjectSpec>>),
    Intersection(Vec<Located<ObjectSpec>>),
    Difference(Vec<Located<ObjectSpec>>),
}

impl ShapeSpec {
    /// An open cylinder or cone (no end caps), which messages call "open cylinder".
    pub fn is_open(&self) -> bool {
        match self {
            ShapeSpec::Cylinder(c) => c.open,
            ShapeSpec::Cone(c) => c.open,
            _ => false,
        }
    }
}

/// The shape registry: one row per shape key, in the order the schema and messages list them.
pub fn shape_kinds<'de, A: de::MapAccess<'de>>() -> [MapKind<'de, ShapeSpec, A>; 20] {
    [
        Kind::new("sphere", "A sphere.", schema_of::<SphereSpec>, |m| {
            Ok(ShapeSpec::Sphere(m.next_value()?))
        }),
        Kind::new(
            "box",
            "An axis-aligned box (rotate it with a transform).",
            schema_of::<BoxSpec>,
            |m| Ok(ShapeSpec::Box(m.next_value()?)),
        ),
        Kind::new(
            "cylinder",
            "A finite cylinder, capped unless open.",
            schema_of::<CylinderSpec>,
            |m| Ok(ShapeSpec::Cylinder(m.next_value()?)),
        ),
        Kind::new(
            "cone",
            "A finite (truncated) cone, capped unless open.",
            schema_of::<ConeSpec>,
            |m| Ok(ShapeSpec::Cone(m.next_value()?)),
        ),
        Kind::new(
            "disc",
            "A disc, or a ring with an inner radius.",
            schema_of::<DiscSpec>,
            |m| Ok(ShapeSpec::Disc(m.next_value()?)),
        ),
        Kind::new("plane", "An infinite plane.", schema_of::<PlaneSpec>, |m| {
            Ok(ShapeSpec::Plane(m.next_value()?))
        }),
        Kind::new(
            "polygon",
            "A planar polygon.",
            schema_of::<PolygonSpec>,
            |m| Ok(ShapeSpec::Polygon(m.next_value()?)),
        ),
        Kind::new(
            "triangle",
            "A triangle (three vertices).",
            schema_of::<PolygonSpec>,
            |m| Ok(ShapeSpec::Triangle(m.next_value()?)),
        ),
        Kind::new(
            "mesh",
            "A triangle mesh, inline or from an OBJ file.",
            schema_of::<MeshSpec>,
            |m| Ok(ShapeSpec::Mesh(m.next_value()?)),
        ),
        Kind::new("torus", "A torus.", schema_of::<TorusSpec>, |m| {
            Ok(ShapeSpec::Torus(m.next_value()?))
        }),
        Kind::new(
            "quadric",
            "A general quadric surface (infinite).",
            schema_of::<QuadricSpec>,
            |m| Ok(ShapeSpec::Quadric(m.next_value()?)),
        ),
        Kind::new(
            "infinite_cylinder",
            "An infinite cylinder.",
            schema_of::<InfiniteCylinderSpec>,
            |m: &mut A| Ok(ShapeSpec::InfiniteCylinder(m.next_value()?)),
        )
        .named("infinite cylinder"),
        Kind::new(
            "infinite_cone",
            "An infinite cone (one nappe).",
            schema_of::<InfiniteConeSpec>,
            |m: &mut A| Ok(ShapeSpec::InfiniteCone(m.next_value()?)),
        )
        .named("infinite cone"),
        Kind::new(
            "group",
            "Objects sharing a transform and a default material.",
            schema_of::<Vec<ObjectSpec>>,
            |m| Ok(ShapeSpec::Group(m.next_value()?)),
        ),
        Kind::new(
            "instance",
            "A placement of a definition, by name.",
            |_| json_schema!({"type": "string"}),
            |m| Ok(ShapeSpec::Instance(m.next_value()?)),
        ),
        Kind::new(
            "height_field",
            "A height field from an image or a function over the unit square.",
            schema_of::<HeightFieldSpec>,
            |m: &mut A| Ok(ShapeSpec::HeightField(m.next_value()?)),
        )
        .named("height field"),
        Kind::new(
            "isosurface",
            "The surface where a function written in the scene equals a threshold.",
            schema_of::<IsosurfaceSpec>,
            |m| Ok(ShapeSpec::Isosurface(m.next_value()?)),
        ),
        Kind::new(
            "union",
            "CSG: everything inside any of the objects.",
            schema_of::<Vec<ObjectSpec>>,
            |m| Ok(ShapeSpec::Union(m.next_value()?)),
        ),
        Kind::new(
            "intersection",
            "CSG: what is inside all of the objects.",
            schema_of::<Vec<ObjectSpec>>,
            |m| Ok(ShapeSpec::Intersection(m.next_value()?)),
        ),
        Kind::new(
            "difference",
            "CSG: the first object minus all the others.",
            schema_of::<Vec<ObjectSpec>>,
            |m| Ok(ShapeSpec::Difference(m.next_value()?)),
        ),
    ]
}

/// Keys every object may carry besides its shape.
pub const COMMON_KEYS: &[&str] = &["material", "transform", "clip"];

/// How messages speak of objects.
const OBJECT: Mapping = Mapping {
    what: "an object",
    noun: "object",
    kind: "shape",
    common: COMMON_KEYS,
    several: " (use a group for several)",
    listed_as_one_of: false,
};

/// An object: one shape key, plus optional `material`, `transform` and `clip`.
#[derive(Clone, Debug)]
pub struct ObjectSpec {
    pub shape: ShapeSpec,
    /// How messages name the shape (its registry row's name: "height field").
    pub shape_name: &'static str,
    pub material: Option<Located<MaterialRef>>,
    pub transform: Vec<TransformStep>,
    pub clip: Vec<ClipSpec>,
}

impl<'de> Deserialize<'de> for ObjectSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> de::Visitor<'de> for Visitor {
            type Value = ObjectSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an object: a mapping with one shape key (sphere, box, mesh, ...)")
            }
            fn visit_map<A: de::MapAccess<'de>>(self, mut map: A) -> Result<ObjectSpec, A::Error> {
                let (mut material, mut transform, mut clip) = (None, None, None);
                let kinds = shape_kinds::<A>();
                let (kind, shape) = one_kind::read(&mut map, &kinds, &OBJECT, |key, map| {
                    match key {
                        "material" => material = Some(map.next_value()?),
                        "transform" => transform = Some(map.next_value()?),
                        _ => clip = Some(map.next_value::<ClipList>()?.0),
                    }
                    Ok(())
                })?;
                Ok(ObjectSpec {
                    shape,
                    shape_name: kind.name,
                    material,
                    transform: transform.unwrap_or_default(),
                    clip: clip.unwrap_or_default(),
                })
            }
        }
        deserializer.deserialize_map(Visitor)
    }
}

impl JsonSchema for ObjectSpec {
    fn schema_name() -> Cow<'static, str> {
        "Object".into()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let common = [
            ("material", generator.subschema_for::<MaterialRef>()),
            ("transform", generator.subschema_for::<Vec<TransformStep>>()),
            ("clip", generator.subschema_for::<ClipList>()),
        ];
        one_kind::schema(
            generator,
            &shape_kinds::<NoMap>(),
            &common,
            "An object: one shape key, plus optional material, transform and clip.",
        )
    }
}

/// A region of space that clips an object (see docs/scene-format.md, "Clipping").
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum ClipSpec {
    Box {
        min: Vector,
        max: Vector,
    },
    Sphere {
        #[serde(default)]
        center: Option<Vector>,
        radius: Positive,
    },
    /// Keeps the side of the plane n . q = distance that the normal points away from.
    Plane {
        normal: Direction,
        #[serde(default)]
        distance: Option<Number>,
    },
}

/// One clip region or a list of them.
#[derive(Clone, Debug, Default)]
pub struct ClipList(pub Vec<ClipSpec>);

impl<'de> Deserialize<'de> for ClipList {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> de::Visitor<'de> for Visitor {
            type Value = ClipList;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a clip region (box, sphere or plane) or a list of them")
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, seq: A) -> Result<ClipList, A::Error> {
                Vec::<ClipSpec>::deserialize(SeqAccessDeserializer::new(seq)).map(ClipList)
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<ClipList, A::Error> {
                ClipSpec::deserialize(MapAccessDeserializer::new(map)).map(|c| ClipList(vec![c]))
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

impl JsonSchema for ClipList {
    fn schema_name() -> Cow<'static, str> {
        "ClipList".into()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let one = generator.subschema_for::<ClipSpec>();
        json_schema!({"oneOf": [one, {"type": "array", "items": one}]})
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn object_error(text: &str) -> String {
        match serde_saphyr::from_str::<ObjectSpec>(text) {
            Ok(object) => panic!("{text} read as {object:?}"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn the_registry_has_each_key_once_and_messages_list_every_key() {
        let kinds = shape_kinds::<NoMap>();
        for (i, kind) in kinds.iter().enumerate() {
            assert!(kinds[..i].iter().all(|k| k.key != kind.key), "{}", kind.key);
            assert!(!COMMON_KEYS.contains(&kind.key), "{}", kind.key);
        }
        let missing = object_error("material: red");
        let unknown = object_error("sphre: { radius: 1 }");
        assert!(unknown.contains("did you mean `sphere`?"), "{unknown}");
        for kind in &kinds {
            assert!(missing.contains(kind.key), "{missing}");
            assert!(unknown.contains(kind.key), "{unknown}");
        }
    }

    #[test]
    fn an_object_reads_its_shape_name_and_common_keys() {
        let object: ObjectSpec = serde_saphyr::from_str(
            "height_field: { function: x }\nmaterial: red\ntransform: [ { translate: [1, 2, 3] } ]\nclip: { sphere: { radius: 1 } }",
        )
        .unwrap();
        assert!(matches!(object.shape, ShapeSpec::HeightField(_)));
        assert_eq!(object.shape_name, "height field");
        assert!(object.material.is_some());
        assert_eq!((object.transform.len(), object.clip.len()), (1, 1));
        let two = object_error("sphere: { radius: 1 }\nbox: { min: [0, 0, 0], max: [1, 1, 1] }");
        assert!(
            two.contains("an object has one shape, this one has `sphere` and `box`"),
            "{two}"
        );
    }
}
