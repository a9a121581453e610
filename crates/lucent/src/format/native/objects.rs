//! Placing objects: groups pass their transform and material on to their children, instances
//! place a definition's geometry (see `definitions`), CSG objects become one tree (see `csg`) and
//! every other object becomes its shapes (see `shapes`), clipped when it says so.

use super::loader::{Loader, NestedInstance, Sink};
use super::spec::{ObjectSpec, ShapeSpec};
use super::transforms::{clip_region, compose, wrap};
use super::values::Located;
use crate::format::LoadError;
use crate::shape::{ClipRegion, Clipped, Shape};
use glam::Affine3A;

impl Loader {
    /// Places one object (and, for groups, its children) into `sink` under `world_from_object`.
    /// `top` is false inside definitions, where instances are recorded rather than expanded.
    pub(super) fn place(
        &mut self,
        object: &Located<ObjectSpec>,
        file: usize,
        parent_from_object: Affine3A,
        inherited_material: Option<u32>,
        sink: &mut Sink,
        top: bool,
    ) -> Result<(), LoadError> {
        let spec = &object.value;
        let local =
            compose(&spec.transform, self.time).map_err(|e| self.animation_error(file, e))?;
        let world_from_object = parent_from_object * local;
        if world_from_object.matrix3.determinant().abs() < 1e-30 || !world_from_object.is_finite() {
            return Err(self.sources[file].error_at(
                object,
                "the transform is degenerate (it flattens the object or is not finite)".into(),
            ));
        }
        let material = match &spec.material {
            Some(reference) => Some(self.material(reference, file)?),
            None => inherited_material,
        };
        let id = self.next_id;
        match &spec.shape {
            ShapeSpec::Group(children) => {
                if !spec.clip.is_empty() {
                    return Err(self.sources[file]
                        .error_at(object, "a group cannot be clipped; clip its objects".into()));
                }
                for child in children {
                    self.place(child, file, world_from_object, material, sink, top)?;
                }
                return Ok(());
            }
            ShapeSpec::Instance(name) => {
                if !spec.clip.is_empty() {
                    return Err(self.sources[file].error_at(
                        object,
                        "an instance cannot be clipped; clip the objects of its definition".into(),
                    ));
                }
                let nested = NestedInstance {
                    name: name.value.clone(),
                    file,
                    line: name.line,
                    column: name.column,
                    definition_from_instance: world_from_object,
                    material,
                };
                // Build it now even inside a definition: unknown names and cycles show early.
                self.definition(&nested)?;
                if top {
                    self.place_instance(&nested, sink)?;
                } else {
                    sink.instances.push(nested);
                }
                return Ok(());
            }
            _ => {}
        }
        self.next_id += 1;
        // Solid textures follow the object: its material copy knows where it is.
        let material = material.map(|m| self.placed_material(m, world_from_object));
        self.normal_mapped = material
            .and_then(|m| self.materials.get(m as usize))
            .and_then(|m| m.textures.as_deref())
            .is_some_and(|t| t.normal_map.is_some());
        let shapes = match &spec.shape {
            ShapeSpec::Union(_) | ShapeSpec::Intersection(_) | ShapeSpec::Difference(_) => {
                // The tree composes the object's own transform into its leaves.
                vec![self.csg(object, file, parent_from_object)?]
            }
            _ => self.object_shapes(object, file, world_from_object)?,
        };
        for shape in shapes {
            sink.shapes.push(shape);
            sink.materials.push(material);
            sink.ids.push(id);
        }
        Ok(())
    }

    /// The shapes of a primitive object (not a group, instance or CSG) under
    /// `world_from_object`, clipped when it says so.
    pub(super) fn object_shapes(
        &mut self,
        object: &Located<ObjectSpec>,
        file: usize,
        world_from_object: Affine3A,
    ) -> Result<Vec<Shape>, LoadError> {
        let spec = &object.value;
        let clipped = !spec.clip.is_empty();
        let build_from = if clipped {
            Affine3A::IDENTITY
        } else {
            world_from_object
        };
        let mut shapes = self.shapes(&spec.shape, build_from, file, object)?;
        if clipped {
            let regions: Vec<ClipRegion> = spec.clip.iter().map(clip_region).collect();
            let before = shapes.len();
            shapes = shapes
                .into_iter()
                .map(|s| Clipped::new(s, regions.clone()))
                .filter(|c| !c.bounds().is_empty())
                .map(|c| wrap(Shape::Clipped(Box::new(c)), world_from_object))
                .collect::<Option<Vec<_>>>()
                .ok_or_else(|| {
                    self.sources[file].error_at(object, "the transform is degenerate".into())
                })?;
            if shapes.is_empty() && before > 0 {
                self.warn(
                    file,
                    object.line,
                    "the clip region does not overlap the object: nothing is left".into(),
                );
            }
        }
        Ok(shapes)
    }
}
