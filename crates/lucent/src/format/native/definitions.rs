//! Definitions and their instances: a definition's objects are built once into a group shared by
//! every instance; instances inside definitions are placed at the top level with the composed
//! transform, so instancing is two levels deep. Unknown names, cycles, nesting depth and the
//! number of placed instances are checked here.

use super::loader::{BuiltDefinition, Loader, NestedInstance, Sink};
use super::transforms::wrap;
use crate::format::LoadError;
use crate::shape::{Group, Shape};
use crate::suggest::did_you_mean;
use glam::Affine3A;
use std::sync::Arc;

impl Loader {
    /// The built geometry of a definition (built once, shared by every instance).
    pub(super) fn definition(
        &mut self,
        at: &NestedInstance,
    ) -> Result<Arc<BuiltDefinition>, LoadError> {
        let name = &at.name;
        let Some(definition) = self.definitions.get(name) else {
            let names: Vec<&str> = self.definitions.keys().map(|s| s.as_str()).collect();
            let hint = if names.is_empty() {
                " (the scene has no definitions)".to_string()
            } else {
                did_you_mean(name, &names)
            };
            return Err(self.sources[at.file].error(
                at.line,
                at.column,
                format!("unknown definition `{name}`{hint}"),
            ));
        };
        if let Some(built) = &definition.built {
            return Ok(built.clone());
        }
        if self.building.contains(name) {
            return Err(self.sources[at.file].error(
                at.line,
                at.column,
                format!(
                    "instancing cycle: `{name}` contains itself (through {} -> {name})",
                    self.building.join(" -> ")
                ),
            ));
        }
        if self.building.len() >= crate::limits::MAX_DEFINITION_DEPTH {
            return Err(self.sources[at.file].error(
                at.line,
                at.column,
                format!(
                    "definitions nest too deeply: more than MAX_DEFINITION_DEPTH = {} definitions place one another (through {} -> {name})",
                    crate::limits::MAX_DEFINITION_DEPTH,
                    self.building.join(" -> ")
                ),
            ));
        }
        let (file, objects) = (definition.file, definition.objects.clone());
        self.building.push(name.clone());
        let mut sink = Sink::default();
        let ids = self.next_id;
        for object in &objects {
            self.place(object, file, Affine3A::IDENTITY, None, &mut sink, false)?;
        }
        // Ids count placements at the top level, not the objects inside definitions.
        self.next_id = ids;
        self.building.pop();
        let group =
            (!sink.shapes.is_empty()).then(|| Arc::new(Group::new(sink.shapes, sink.materials)));
        let built = Arc::new(BuiltDefinition {
            group,
            instances: sink.instances,
        });
        if let Some(definition) = self.definitions.get_mut(name) {
            definition.built = Some(built.clone());
        }
        Ok(built)
    }

    /// Places an instance at the top level: its group under the instance's transform, and the
    /// instances inside its definition with the composed transforms.
    pub(super) fn place_instance(
        &mut self,
        at: &NestedInstance,
        sink: &mut Sink,
    ) -> Result<(), LoadError> {
        let built = self.definition(at)?;
        // Definitions placing several copies of one another multiply: 2 copies over 40 levels
        // would be a trillion instances.
        self.placed_instances += 1;
        if self.placed_instances > crate::limits::MAX_PLACED_INSTANCES {
            return Err(self.sources[at.file].error(
                at.line,
                at.column,
                format!(
                    "too many instances: nested definitions place more than MAX_PLACED_INSTANCES = {}",
                    crate::limits::MAX_PLACED_INSTANCES
                ),
            ));
        }
        let id = self.next_id;
        self.next_id += 1;
        if let Some(group) = &built.group {
            let shape = wrap(Shape::Group(group.clone()), at.definition_from_instance).ok_or_else(
                || {
                    self.sources[at.file].error(
                        at.line,
                        at.column,
                        "the instance's transform is degenerate".into(),
                    )
                },
            )?;
            let material = at
                .material
                .map(|m| self.placed_material(m, at.definition_from_instance));
            sink.shapes.push(shape);
            sink.materials.push(material);
            sink.ids.push(id);
        }
        for nested in &built.instances {
            let composed = NestedInstance {
                definition_from_instance: at.definition_from_instance
                    * nested.definition_from_instance,
                material: nested.material.or(at.material),
                ..nested.clone()
            };
            self.place_instance(&composed, sink)?;
        }
        Ok(())
    }
}
