//! Resolving a parse into a scene: materials and definitions are registered from every file
//! first (names must be unique across files), then the camera and image settings are chosen,
//! the lights added and the objects placed.

use super::lights;
use super::loader::{Definition, Loader, Sink, DEFAULT_MATERIAL};
use crate::format::{LoadError, Loaded};
use crate::material::Material;
use glam::Affine3A;
use std::collections::HashMap;

impl Loader {
    pub(super) fn resolve(self, root: usize) -> Result<Loaded, LoadError> {
        self.resolve_named(root).map(|(loaded, _)| loaded)
    }

    /// The scene, and the material index of each material name.
    pub(super) fn resolve_named(
        mut self,
        root: usize,
    ) -> Result<(Loaded, HashMap<String, u32>), LoadError> {
        let files = std::mem::take(&mut self.files);
        self.materials.push(Material::default());
        for (file, scene_file) in &files {
            for (name, spec) in &scene_file.materials {
                if let Some((_, first, line, column)) = self.material_names.get(&name.value) {
                    let first = &self.sources[*first];
                    return Err(self.sources[*file].error_at(
                        name,
                        format!(
                            "material `{}` is defined twice (first at {}:{line}:{column})",
                            name.value,
                            first.path.display()
                        ),
                    ));
                }
                let index = self.materials.len() as u32;
                let material = self.material_from(spec, *file)?;
                self.materials.push(material);
                self.material_names
                    .insert(name.value.clone(), (index, *file, name.line, name.column));
            }
        }
        for (file, scene_file) in &files {
            for (name, objects) in &scene_file.definitions {
                if let Some(first) = self.definitions.get(&name.value) {
                    let first_path = self.sources[first.file].path.display().to_string();
                    return Err(self.sources[*file].error_at(
                        name,
                        format!(
                            "definition `{}` is defined twice (first at {first_path}:{}:{})",
                            name.value, first.line, first.column
                        ),
                    ));
                }
                self.definitions.insert(
                    name.value.clone(),
                    Definition {
                        file: *file,
                        line: name.line,
                        column: name.column,
                        objects: objects.clone(),
                        built: None,
                    },
                );
            }
        }

        let mut scene = self.scene_with_camera(&files, root)?;
        for (file, scene_file) in &files {
            for entry in &scene_file.lights {
                match lights::lighting(entry, self.time) {
                    Ok(lights::Lighting::Light(light)) => scene.lights.push(light),
                    Ok(lights::Lighting::Ambient(color)) => scene.ambient += color,
                    Err(lights::LightError::At(message)) => {
                        return Err(self.sources[*file].error_at(entry, message))
                    }
                    Err(lights::LightError::Animation(e)) => {
                        return Err(self.animation_error(*file, e))
                    }
                }
            }
        }

        let mut top = Sink::default();
        for (file, scene_file) in &files {
            for object in &scene_file.objects {
                self.place(
                    object,
                    *file,
                    Affine3A::IDENTITY,
                    Some(DEFAULT_MATERIAL),
                    &mut top,
                    true,
                )?;
            }
        }
        scene.materials = std::mem::take(&mut self.materials);
        for ((shape, material), id) in top.shapes.into_iter().zip(top.materials).zip(top.ids) {
            scene.add_shape(shape, material.unwrap_or(DEFAULT_MATERIAL), id);
        }
        let names = self
            .material_names
            .iter()
            .map(|(name, (index, ..))| (name.clone(), *index))
            .collect();
        let loaded = Loaded {
            scene,
            warnings: self.warnings,
        };
        Ok((loaded, names))
    }
}
