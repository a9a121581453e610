//! A Python scene's geometry in one of two states: editable (its shapes in the scene, in file
//! order, for `add_*` to extend) or prepared (its shapes in the BVH of the last render, kept for
//! the next render while no geometry is added). Adding geometry after a render takes the scene
//! back out of the BVH; the next render builds it again.

use lucent::render::Prepared;
use lucent::scene::Scene;
use lucent::threads::{with_thread_pool, ThreadError};

pub enum Geometry {
    Editable(Scene),
    Prepared(Prepared),
}

impl Geometry {
    /// The scene (when prepared, its shapes are in the BVH: see [`Geometry::shape_count`]).
    pub fn scene(&self) -> &Scene {
        match self {
            Geometry::Editable(scene) => scene,
            Geometry::Prepared(prepared) => prepared.scene(),
        }
    }

    /// Primitives in the scene, wherever they are.
    pub fn shape_count(&self) -> usize {
        match self {
            Geometry::Editable(scene) => scene.shapes.len(),
            Geometry::Prepared(prepared) => prepared.accel().len(),
        }
    }

    /// The scene to edit, its shapes taken back out of the BVH (in file order) if it was
    /// prepared.
    pub fn editable(&mut self) -> &mut Scene {
        match self {
            Geometry::Editable(scene) => scene,
            Geometry::Prepared(prepared) => {
                // A stand-in for the moment the prepared scene is moved out (a camera and one
                // material: nothing to build).
                let stand_in = Scene::new(prepared.scene().camera.clone(), 1, 1);
                if let Geometry::Prepared(prepared) =
                    std::mem::replace(self, Geometry::Editable(stand_in))
                {
                    *self = Geometry::Editable(prepared.into_scene());
                }
                self.editable()
            }
        }
    }

    /// The scene ready to render, its BVH built first on `threads` threads (0: all cores) if
    /// it was editable, and whether it was built by this call. Where no thread pool can be
    /// started, the scene stays editable, whole.
    pub fn prepared(&mut self, threads: usize) -> Result<(&Prepared, bool), ThreadError> {
        match self {
            Geometry::Prepared(prepared) => Ok((prepared, false)),
            Geometry::Editable(scene) => {
                let prepared = with_thread_pool(threads, || {
                    let stand_in = Scene::new(scene.camera.clone(), 1, 1);
                    Prepared::build(std::mem::replace(scene, stand_in))
                })?;
                *self = Geometry::Prepared(prepared);
                let (prepared, _) = self.prepared(threads)?;
                Ok((prepared, true))
            }
        }
    }
}
