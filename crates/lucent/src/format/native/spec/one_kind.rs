//! Mappings with exactly one kind key plus optional common keys: an object (one shape key, and
//! `material`, `transform`, `clip`), a texture (one pattern key, and `color_map`, `colors`, ...)
//! and a bump map (one bump key, and `amount`, `transform`). Each of them has a table of
//! [`Kind`]s, one row per kind key, that its reader ([`read`]), its schema ([`schema`]) and its
//! messages all read, so a new kind is one new row.
//!
//! A row's `parse` reads the key's value from the serde map `A` being visited; tables are
//! therefore functions generic over `A` (`fn kinds<'de, A: MapAccess<'de>>() -> [Kind<..>; N]`),
//! and code that only needs the keys, names and schemas reads them with `A` = [`NoMap`].

use crate::suggest::did_you_mean;
use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde::de::{self, DeserializeSeed, MapAccess};

/// A schema, made when the generator asks (so that it registers the types it names).
pub type SchemaOf = fn(&mut SchemaGenerator) -> Schema;

/// The [`SchemaOf`] of the type `T`.
pub fn schema_of<T: JsonSchema>(generator: &mut SchemaGenerator) -> Schema {
    generator.subschema_for::<T>()
}

/// One kind key of a mapping: how it is written, named, described and read.
pub struct Kind<T, A, E> {
    /// The key as written in a scene: `infinite_cylinder`.
    pub key: &'static str,
    /// How messages name the kind: "infinite cylinder" (by default the key).
    pub name: &'static str,
    /// The schema's description of a mapping of this kind.
    pub description: &'static str,
    /// The schema of the key's value.
    pub schema: SchemaOf,
    /// Reads the key's value (the map is just past the key).
    pub parse: fn(&mut A) -> Result<T, E>,
}

impl<T, A, E> Kind<T, A, E> {
    /// A kind that messages name by its key.
    pub fn new(
        key: &'static str,
        description: &'static str,
        schema: SchemaOf,
        parse: fn(&mut A) -> Result<T, E>,
    ) -> Self {
        Kind {
            key,
            name: key,
            description,
            schema,
            parse,
        }
    }

    /// The same kind, named `name` in messages.
    pub fn named(self, name: &'static str) -> Self {
        Kind { name, ..self }
    }
}

/// A row of a table read from the serde map `A` (its errors are the map's).
pub type MapKind<'de, T, A> = Kind<T, A, <A as MapAccess<'de>>::Error>;

/// How messages speak of one sort of mapping.
pub struct Mapping {
    /// The mapping with its article, as messages start: "an object".
    pub what: &'static str,
    /// Its word in "unknown object key": "object".
    pub noun: &'static str,
    /// What its kind key chooses: "shape", "pattern".
    pub kind: &'static str,
    /// The keys it may have besides its kind key.
    pub common: &'static [&'static str],
    /// After "this one has `a` and `b`": how to combine several instead (may be empty).
    pub several: &'static str,
    /// Messages list the kind keys as "one of a, b or c" (bump maps) rather than as "one shape
    /// (a, b, c)" and "a shape key (a, b or c)".
    pub listed_as_one_of: bool,
}

impl Mapping {
    fn unknown<T, A, E>(&self, key: &str, kinds: &[Kind<T, A, E>]) -> String {
        let keys: Vec<&str> = kinds.iter().map(|k| k.key).collect();
        let known: Vec<&str> = keys.iter().chain(self.common).copied().collect();
        let choices = if self.listed_as_one_of {
            format!("one of {}", keys.join(", "))
        } else {
            format!("one {} ({})", self.kind, keys.join(", "))
        };
        format!(
            "unknown {} key `{key}`{}; {} has {choices} and may have {}",
            self.noun,
            did_you_mean(key, &known),
            self.what,
            self.common.join(", ")
        )
    }

    fn two_kinds(&self, first: &str, second: &str) -> String {
        format!(
            "{} has one {}, this one has `{first}` and `{second}`{}",
            self.what, self.kind, self.several
        )
    }

    fn missing<T, A, E>(&self, kinds: &[Kind<T, A, E>]) -> String {
        let keys: Vec<&str> = kinds.iter().map(|k| k.key).collect();
        let listed = match keys.split_last() {
            Some((last, [])) => last.to_string(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
            None => String::new(),
        };
        if self.listed_as_one_of {
            format!("{} needs one of {listed}", self.what)
        } else {
            format!("{} needs a {} key ({listed})", self.what, self.kind)
        }
    }
}

/// Reads a mapping of `kinds`: exactly one kind key, read by its row, and any of
/// `mapping.common`, each handed to `common` with the map just past the key. Returns the row
/// and what it read.
pub fn read<'de, 'k, T, A: MapAccess<'de>>(
    map: &mut A,
    kinds: &'k [MapKind<'de, T, A>],
    mapping: &Mapping,
    mut common: impl FnMut(&str, &mut A) -> Result<(), A::Error>,
) -> Result<(&'k MapKind<'de, T, A>, T), A::Error> {
    let mut found: Option<(&MapKind<'de, T, A>, T)> = None;
    // Common keys seen, by their index in `mapping.common`.
    let mut seen = 0u64;
    while let Some(key) = map.next_key::<String>()? {
        let duplicate = || de::Error::custom(format!("duplicate key `{key}`"));
        if let Some(kind) = kinds.iter().find(|k| k.key == key) {
            match &found {
                Some((first, _)) if first.key == key => return Err(duplicate()),
                Some((first, _)) => {
                    return Err(de::Error::custom(mapping.two_kinds(first.key, &key)))
                }
                None => found = Some((kind, (kind.parse)(map)?)),
            }
        } else if let Some(index) = mapping.common.iter().position(|c| *c == key) {
            if seen & (1 << index) != 0 {
                return Err(duplicate());
            }
            seen |= 1 << index;
            common(&key, map)?;
        } else {
            return Err(de::Error::custom(mapping.unknown(&key, kinds)));
        }
    }
    found.ok_or_else(|| de::Error::custom(mapping.missing(kinds)))
}

/// The schema of a mapping of `kinds`: one variant per kind, each requiring its kind key and
/// allowing the `common` keys with their schemas (made before the kinds', as the generator
/// numbers types of the same name in the order it meets them).
pub fn schema<T, A, E>(
    generator: &mut SchemaGenerator,
    kinds: &[Kind<T, A, E>],
    common: &[(&str, Schema)],
    description: &str,
) -> Schema {
    let variants: Vec<Schema> = kinds
        .iter()
        .map(|kind| {
            let mut properties = serde_json::Map::new();
            properties.insert(kind.key.into(), (kind.schema)(generator).into());
            for (key, schema) in common {
                properties.insert((*key).into(), schema.clone().into());
            }
            json_schema!({
                "type": "object",
                "description": kind.description,
                "required": [kind.key],
                "additionalProperties": false,
                "properties": properties
            })
        })
        .collect();
    json_schema!({"description": description, "oneOf": variants})
}

/// A map that is never read: the `A` of tables read only for their keys, names and schemas.
pub enum NoMap {}

impl<'de> MapAccess<'de> for NoMap {
    type Error = de::value::Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        _: K,
    ) -> Result<Option<K::Value>, Self::Error> {
        match *self {}
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, _: V) -> Result<V::Value, Self::Error> {
        match *self {}
    }
}
