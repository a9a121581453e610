//! Primitive shapes from their specs: each is baked into world space where the shape can absorb
//! the transform exactly (a sphere under a similarity, a box without rotation) and wrapped in
//! its transform otherwise. Meshes and height fields are in `meshes`.

use super::loader::Loader;
use super::source::parse_expression;
use super::spec::{self, ObjectSpec, ShapeSpec};
use super::transforms::{is_axis_aligned, similarity_scale, wrap};
use super::values::Located;
use crate::format::LoadError;
use crate::shape::{
    polygon_shapes, Cone, Container, Cuboid, Disc, InfiniteCone, InfiniteCylinder, Isosurface,
    Plane, Quadric, Shape, Sphere, Torus,
};
use glam::{Affine3A, Vec3};
use std::sync::Arc;

impl Loader {
    /// The shapes of one primitive under `world_from_object`: baked into world space where the
    /// shape can absorb the transform exactly, otherwise wrapped.
    pub(super) fn shapes(
        &mut self,
        spec: &ShapeSpec,
        m: Affine3A,
        file: usize,
        object: &Located<ObjectSpec>,
    ) -> Result<Vec<Shape>, LoadError> {
        let source = &self.sources[file];
        let invalid = |message: String| source.error_at(object, message);
        let degenerate = || invalid("the transform is degenerate".into());
        let similarity = similarity_scale(&m);
        let point = |p: Vec3| m.transform_point3(p);
        let direction = |d: Vec3| m.transform_vector3(d);
        let one = |shape: Shape| Ok(vec![shape]);
        match spec {
            ShapeSpec::Sphere(s) => {
                let radius = if s.inside_only {
                    -s.radius.0
                } else {
                    s.radius.0
                };
                match similarity {
                    Some(scale) => one(Shape::Sphere(Sphere::new(
                        point(s.center.vec3()),
                        radius * scale,
                    ))),
                    None => wrap(Shape::Sphere(Sphere::new(s.center.vec3(), radius)), m)
                        .map_or_else(|| Err(degenerate()), one),
                }
            }
            ShapeSpec::Box(b) => {
                let (min, max) = (b.min.vec3(), b.max.vec3());
                if !(min.cmplt(max).all()) {
                    return Err(invalid(format!(
                        "a box needs min < max on every axis, got min {min} and max {max}"
                    )));
                }
                if is_axis_aligned(&m) {
                    let (a, b) = (point(min), point(max));
                    if let Some(cuboid) = Cuboid::new(a.min(b), a.max(b)) {
                        return one(Shape::Cuboid(cuboid));
                    }
                }
                let cuboid =
                    Cuboid::new(min, max).ok_or_else(|| invalid("degenerate box".into()))?;
                wrap(Shape::Cuboid(cuboid), m).map_or_else(|| Err(degenerate()), one)
            }
            ShapeSpec::Cylinder(c) => self.cone(
                c.base.vec3(),
                c.radius.0,
                c.top.vec3(),
                c.radius.0,
                !c.open,
                false,
                m,
                file,
                object,
            ),
            ShapeSpec::Cone(c) => {
                if c.inside_only && !c.open {
                    return Err(invalid(
                        "`inside_only` needs an open cone (`open: true`)".into(),
                    ));
                }
                self.cone(
                    c.base.vec3(),
                    c.base_radius.0,
                    c.apex.vec3(),
                    c.apex_radius.0,
                    !c.open,
                    c.inside_only,
                    m,
                    file,
                    object,
                )
            }
            ShapeSpec::Disc(d) => {
                if d.inner_radius.0 >= d.radius.0 {
                    return Err(invalid(format!(
                        "a disc's inner_radius ({}) must be smaller than its radius ({})",
                        d.inner_radius.0, d.radius.0
                    )));
                }
                let make = |center, normal, scale: f32| {
                    Disc::new(center, normal, d.radius.0 * scale, d.inner_radius.0 * scale)
                };
                match similarity {
                    Some(scale) => make(point(d.center.vec3()), direction(d.normal.vec3()), scale)
                        .map(Shape::Disc)
                        .map_or_else(|| Err(invalid("degenerate disc".into())), one),
                    None => make(d.center.vec3(), d.normal.vec3(), 1.0)
                        .and_then(|disc| wrap(Shape::Disc(disc), m))
                        .map_or_else(|| Err(degenerate()), one),
                }
            }
            ShapeSpec::Plane(p) => {
                let normal = p.normal.vec3().normalize();
                let on_plane = normal * p.distance.map_or(0.0, |d| d.0);
                let world_normal = m.matrix3.inverse().transpose() * normal;
                Plane::new(point(on_plane), world_normal)
                    .map(Shape::Plane)
                    .map_or_else(|| Err(degenerate()), one)
            }
            ShapeSpec::Polygon(p) | ShapeSpec::Triangle(p) => {
                if matches!(spec, ShapeSpec::Triangle(_)) && p.vertices.len() != 3 {
                    return Err(invalid(format!(
                        "a triangle has 3 vertices, this one has {}",
                        p.vertices.len()
                    )));
                }
                if p.vertices.len() < 3 {
                    return Err(invalid(format!(
                        "a polygon needs at least 3 vertices, this one has {}",
                        p.vertices.len()
                    )));
                }
                let normals = p.normals.as_deref().unwrap_or(&[]);
                if !normals.is_empty() && normals.len() != p.vertices.len() {
                    return Err(invalid(format!(
                        "{} normals for {} vertices: give one normal per vertex",
                        normals.len(),
                        p.vertices.len()
                    )));
                }
                let normal_matrix = m.matrix3.inverse().transpose();
                let shapes = polygon_shapes(
                    p.vertices.iter().map(|v| point(v.vec3())).collect(),
                    normals.iter().map(|n| normal_matrix * n.vec3()).collect(),
                );
                if shapes.is_empty() {
                    self.warn(
                        file,
                        object.line,
                        "degenerate polygon (no area) skipped".into(),
                    );
                }
                Ok(shapes)
            }
            ShapeSpec::Mesh(mesh) => self.mesh(mesh, m, file, object),
            ShapeSpec::Torus(t) => {
                let make = |center, axis, scale: f32| {
                    Torus::new(
                        center,
                        axis,
                        t.major_radius.0 * scale,
                        t.minor_radius.0 * scale,
                    )
                };
                match similarity {
                    Some(scale) => make(point(t.center.vec3()), direction(t.axis.vec3()), scale)
                        .map(|t| Shape::Torus(Box::new(t)))
                        .map_or_else(|| Err(invalid("degenerate torus".into())), one),
                    None => make(t.center.vec3(), t.axis.vec3(), 1.0)
                        .and_then(|torus| wrap(Shape::Torus(Box::new(torus)), m))
                        .map_or_else(|| Err(degenerate()), one),
                }
            }
            ShapeSpec::Quadric(q) => {
                let coefficients = q.coefficients.map(|c| c.0);
                let quadric = Quadric::new(coefficients).ok_or_else(|| {
                    invalid("a quadric needs a non-zero coefficient of x, y or z".into())
                })?;
                quadric
                    .transformed(&m)
                    .map(|q| Shape::Quadric(Box::new(q)))
                    .map_or_else(|| Err(degenerate()), one)
            }
            ShapeSpec::InfiniteCylinder(c) => {
                let make = |p, axis, scale: f32| InfiniteCylinder::new(p, axis, c.radius.0 * scale);
                match similarity {
                    Some(scale) => make(point(c.point.vec3()), direction(c.axis.vec3()), scale)
                        .map(Shape::InfiniteCylinder)
                        .map_or_else(|| Err(invalid("degenerate cylinder".into())), one),
                    None => make(c.point.vec3(), c.axis.vec3(), 1.0)
                        .and_then(|s| wrap(Shape::InfiniteCylinder(s), m))
                        .map_or_else(|| Err(degenerate()), one),
                }
            }
            ShapeSpec::InfiniteCone(c) => {
                if c.half_angle.0 >= 90.0 {
                    return Err(invalid(format!(
                        "an infinite cone's half_angle must be below 90 degrees, got {}",
                        c.half_angle.0
                    )));
                }
                let make = |apex, axis| InfiniteCone::new(apex, axis, c.half_angle.0);
                match similarity {
                    Some(_) => make(point(c.apex.vec3()), direction(c.axis.vec3()))
                        .map(Shape::InfiniteCone)
                        .map_or_else(|| Err(invalid("degenerate cone".into())), one),
                    None => make(c.apex.vec3(), c.axis.vec3())
                        .and_then(|s| wrap(Shape::InfiniteCone(s), m))
                        .map_or_else(|| Err(degenerate()), one),
                }
            }
            ShapeSpec::HeightField(h) => {
                let field = self.height_field(h, file)?;
                wrap(Shape::HeightField(Box::new(field)), m).map_or_else(|| Err(degenerate()), one)
            }
            ShapeSpec::Isosurface(i) => {
                let source = &self.sources[file];
                let expression = parse_expression(source, &i.function, &i.parameters)?;
                let container = match &i.container {
                    spec::ContainerSpec::Box { min, max } => {
                        let (a, b) = (min.vec3(), max.vec3());
                        if !a.cmplt(b).all() {
                            return Err(invalid(
                                "an isosurface's container box needs min < max on every axis"
                                    .into(),
                            ));
                        }
                        Container::Box(crate::geometry::Aabb::new(a, b))
                    }
                    spec::ContainerSpec::Sphere { center, radius } => Container::Sphere {
                        center: center.map_or(Vec3::ZERO, |c| c.vec3()),
                        radius: radius.0,
                    },
                };
                let threshold = i.threshold.map_or(0.0, |t| t.0);
                let surface = Isosurface::new(Arc::new(expression), threshold, container)
                    .ok_or_else(|| invalid("invalid isosurface".into()))?;
                wrap(Shape::Isosurface(Box::new(surface)), m).map_or_else(|| Err(degenerate()), one)
            }
            ShapeSpec::Group(_)
            | ShapeSpec::Instance(_)
            | ShapeSpec::Union(_)
            | ShapeSpec::Intersection(_)
            | ShapeSpec::Difference(_) => Ok(Vec::new()),
        }
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn cone(
        &mut self,
        base: Vec3,
        base_radius: f32,
        apex: Vec3,
        apex_radius: f32,
        capped: bool,
        inside_only: bool,
        m: Affine3A,
        file: usize,
        object: &Located<ObjectSpec>,
    ) -> Result<Vec<Shape>, LoadError> {
        let source = &self.sources[file];
        let sign = if inside_only { -1.0 } else { 1.0 };
        let make = |base, base_radius: f32, apex, apex_radius: f32| {
            if capped {
                Cone::capped(base, base_radius, apex, apex_radius)
            } else {
                Cone::new(base, sign * base_radius, apex, sign * apex_radius)
            }
        };
        let shape = match similarity_scale(&m) {
            Some(scale) => make(
                m.transform_point3(base),
                base_radius * scale,
                m.transform_point3(apex),
                apex_radius * scale,
            )
            .map(Shape::Cone),
            None => {
                make(base, base_radius, apex, apex_radius).and_then(|c| wrap(Shape::Cone(c), m))
            }
        };
        shape.map(|s| vec![s]).ok_or_else(|| {
            source.error_at(
                object,
                "degenerate cone or cylinder: base and apex coincide, or both radii are 0".into(),
            )
        })
    }
}
