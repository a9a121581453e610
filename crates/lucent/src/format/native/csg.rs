//! CSG objects (`union`, `intersection`, `difference`): the tree of operations with every leaf
//! placed in world space; a leaf that is not a closed solid is reported by the name the scene
//! gives its shape.

use super::loader::Loader;
use super::spec::{ObjectSpec, ShapeSpec};
use super::transforms::compose;
use super::values::Located;
use crate::format::LoadError;
use crate::shape::{Csg, CsgError, CsgNode, CsgOperation, Group, Shape};
use glam::Affine3A;
use std::sync::Arc;

impl Loader {
    /// A CSG object: its tree with every leaf placed in world space.
    pub(super) fn csg(
        &mut self,
        object: &Located<ObjectSpec>,
        file: usize,
        world_from_parent: Affine3A,
    ) -> Result<Shape, LoadError> {
        let mut leaves = Vec::new();
        let tree = self.csg_node(object, file, world_from_parent, None, &mut leaves)?;
        let csg = Csg::new(tree).map_err(|e| match e {
            CsgError::NotClosed { leaf } => {
                let (kind, line, column) = leaves.get(leaf).cloned().unwrap_or_default();
                self.sources[file].error(
                    line,
                    column,
                    format!(
                        "this {kind} is not a closed solid, so it cannot be part of an intersection, a difference or a union nested in another CSG object (only a top-level union may hold surfaces such as polygons, triangles, discs, open cones, infinite cones, height fields and open meshes directly)"
                    ),
                )
            }
            other => self.sources[file].error_at(object, format!("invalid CSG: {other}")),
        })?;
        Ok(Shape::Csg(Box::new(csg)))
    }

    /// One node of a CSG tree. `leaves` records, depth first, each leaf's kind and place, to
    /// name it in errors.
    pub(super) fn csg_node(
        &mut self,
        object: &Located<ObjectSpec>,
        file: usize,
        parent_from_object: Affine3A,
        inherited_material: Option<u32>,
        leaves: &mut Vec<(String, usize, usize)>,
    ) -> Result<CsgNode, LoadError> {
        let spec = &object.value;
        let world_from_object = parent_from_object
            * compose(&spec.transform, self.time).map_err(|e| self.animation_error(file, e))?;
        let material = match &spec.material {
            Some(reference) => Some(self.material(reference, file)?),
            None => inherited_material,
        };
        let (operation, children) =
            match &spec.shape {
                ShapeSpec::Union(c) | ShapeSpec::Group(c) => (CsgOperation::Union, c),
                ShapeSpec::Intersection(c) => (CsgOperation::Intersection, c),
                ShapeSpec::Difference(c) => (CsgOperation::Difference, c),
                ShapeSpec::Instance(_) => return Err(self.sources[file].error_at(
                    object,
                    "an instance cannot be part of a CSG operation; use the definition's objects"
                        .into(),
                )),
                _ => {
                    let mut shapes = self.object_shapes(object, file, world_from_object)?;
                    let open = if spec.shape.is_open() { "open " } else { "" };
                    leaves.push((
                        format!("{open}{}", spec.shape_name),
                        object.line,
                        object.column,
                    ));
                    // A mesh is one solid: its triangles become one leaf with its own BVH.
                    let shape = if shapes.len() == 1 {
                        shapes.remove(0)
                    } else {
                        let count = shapes.len();
                        Shape::Group(Arc::new(Group::new(shapes, vec![None; count])))
                    };
                    let material = material.map(|m| self.placed_material(m, world_from_object));
                    return Ok(CsgNode::leaf(shape, material));
                }
            };
        if (operation != CsgOperation::Union || matches!(spec.shape, ShapeSpec::Union(_)))
            && children.is_empty()
        {
            return Err(self.sources[file]
                .error_at(object, "a CSG operation needs at least one object".into()));
        }
        if !spec.clip.is_empty() {
            return Err(self.sources[file].error_at(
                object,
                "a CSG operation cannot be clipped; intersect it with the region instead".into(),
            ));
        }
        let mut nodes = Vec::with_capacity(children.len());
        for child in children {
            nodes.push(self.csg_node(child, file, world_from_object, material, leaves)?);
        }
        Ok(CsgNode::operation(operation, nodes))
    }
}
