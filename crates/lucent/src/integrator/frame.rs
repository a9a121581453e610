//! The path tracer's local shading frame: z along the shading normal, x and y in its plane. An
//! isotropic BSDF does not care how x turns, so the frame is Duff et al.'s basis from the normal
//! alone; an anisotropic one (different GGX α along x and y) follows the surface's uv
//! parametrisation as Mitsuba 3's does: x is dP/du projected onto the shading normal's plane
//! ([`uv_tangent`]), y = n × x, and the normal's basis stands in where a shape has no dP/du (or it
//! is degenerate, a sphere's poles).

use crate::geometry::orthonormal_basis;
use crate::shape::Shape;
use crate::texture::uv_derivatives;
use glam::Vec3;

/// A local shading frame: z along the normal.
#[derive(Clone, Copy, Debug)]
pub(super) struct Frame {
    pub tangent: Vec3,
    pub bitangent: Vec3,
    pub normal: Vec3,
}

impl Frame {
    /// Any frame around `normal` (unit).
    #[inline]
    pub fn new(normal: Vec3) -> Frame {
        let (tangent, bitangent) = orthonormal_basis(normal);
        Frame {
            tangent,
            bitangent,
            normal,
        }
    }

    /// The frame whose x axis is `tangent` projected onto the plane of `normal` (unit), y =
    /// normal × x (so a normal turned around keeps x and mirrors y: the BSDF's lobes stay put,
    /// as under Mitsuba's `twosided`); [`Frame::new`] where the projection is (nearly) zero.
    #[inline]
    pub fn with_tangent(normal: Vec3, tangent: Option<Vec3>) -> Frame {
        let Some(tangent) = tangent else {
            return Frame::new(normal);
        };
        let projected = tangent - normal * normal.dot(tangent);
        let length = projected.length();
        if !(length > 1e-6 * tangent.length()) || !length.is_finite() {
            return Frame::new(normal);
        }
        let tangent = projected / length;
        Frame {
            tangent,
            bitangent: normal.cross(tangent),
            normal,
        }
    }

    #[inline]
    pub fn to_local(self, v: Vec3) -> Vec3 {
        Vec3::new(
            v.dot(self.tangent),
            v.dot(self.bitangent),
            v.dot(self.normal),
        )
    }

    #[inline]
    pub fn to_world(self, v: Vec3) -> Vec3 {
        self.tangent * v.x + self.bitangent * v.y + self.normal * v.z
    }
}

/// World-space dP/du at `point` of the shape hit (part `part` of an instance), in the surface's
/// own uv: a triangle's from its corners' uvs (its barycentric uv without them: the edge v1 −
/// v0, as Mitsuba's meshes without uvs), a sphere's along its longitude (u = atan2(y, x) / 2π +
/// 1/2 about its z axis: dP/du ∝ (−y, x, 0) from the centre), through transforms and instances.
/// None for the other shapes (the caller falls back to the normal's basis); the length is not
/// meaningful, only the direction.
pub(super) fn uv_tangent(shape: &Shape, part: u32, point: Vec3) -> Option<Vec3> {
    match shape {
        Shape::Triangle(triangle) => match triangle.uvs() {
            Some(uvs) => uv_derivatives(triangle.vertices(), uvs).map(|[dpdu, _]| dpdu),
            None => Some(triangle.v1() - triangle.v0()),
        },
        Shape::Sphere(sphere) => {
            let d = point - sphere.center;
            Some(Vec3::new(-d.y, d.x, 0.0))
        }
        Shape::Group(group) => uv_tangent(group.accel.shapes().get(part as usize)?, 0, point),
        Shape::Transformed(placed) => {
            let local = placed.object_from_world.transform_point3(point);
            uv_tangent(&placed.shape, part, local)
                .map(|dpdu| placed.world_from_object.transform_vector3(dpdu))
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::{Sphere, Triangle};
    use glam::{Affine3A, Vec2};

    fn orthonormal(frame: Frame) {
        for (a, b) in [
            (frame.tangent, frame.bitangent),
            (frame.tangent, frame.normal),
            (frame.bitangent, frame.normal),
        ] {
            assert!(a.dot(b).abs() < 1e-5);
        }
        for v in [frame.tangent, frame.bitangent, frame.normal] {
            assert!((v.length() - 1.0).abs() < 1e-5);
        }
        // Right-handed: x × y = z.
        assert!(frame.tangent.cross(frame.bitangent).distance(frame.normal) < 1e-5);
    }

    #[test]
    fn the_tangent_is_projected_onto_the_normals_plane() {
        let n = Vec3::new(0.0, 0.6, 0.8);
        let frame = Frame::with_tangent(n, Some(Vec3::new(2.0, 1.0, 0.0)));
        orthonormal(frame);
        // (2, 1, 0) minus its normal part 0.6 (0, 0.6, 0.8) = (2, 0.64, -0.48), normalised.
        let expected = Vec3::new(2.0, 0.64, -0.48).normalize();
        assert!(frame.tangent.distance(expected) < 1e-6, "{}", frame.tangent);
        // Turning the normal around keeps x (Mitsuba's twosided flips z only).
        let back = Frame::with_tangent(-n, Some(Vec3::new(2.0, 1.0, 0.0)));
        assert!(back.tangent.distance(expected) < 1e-6);
        assert!(back.bitangent.distance(-frame.bitangent) < 1e-6);
        // Local and world round-trip.
        let v = Vec3::new(0.3, -0.5, 0.7);
        assert!(frame.to_world(frame.to_local(v)).distance(v) < 1e-6);
    }

    #[test]
    fn no_or_a_normal_tangent_falls_back_to_the_normals_basis() {
        let n = Vec3::new(0.0, 0.0, 1.0);
        for tangent in [None, Some(Vec3::ZERO), Some(n * 3.0), Some(Vec3::NAN)] {
            let frame = Frame::with_tangent(n, tangent);
            let basis = Frame::new(n);
            assert_eq!(frame.tangent, basis.tangent);
            assert_eq!(frame.bitangent, basis.bitangent);
        }
    }

    #[test]
    fn triangles_take_dpdu_from_their_uvs_or_their_first_edge() {
        let (p0, p1, p2) = (
            Vec3::ZERO,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.0, 3.0, 0.0),
        );
        let plain = Triangle::new(p0, p1, p2).unwrap();
        let shape = Shape::Triangle(plain.clone());
        assert_eq!(uv_tangent(&shape, 0, Vec3::ZERO), Some(p1 - p0));
        // u runs along y: corner 2 has u = 1, corner 1 v = 1: dP/du = (p2 - p0) / 1.
        let turned = plain.with_uvs([Vec2::ZERO, Vec2::new(0.0, 1.0), Vec2::new(1.0, 0.0)]);
        let dpdu = uv_tangent(&Shape::Triangle(turned), 0, Vec3::ZERO).unwrap();
        assert!(dpdu.distance(Vec3::new(0.0, 3.0, 0.0)) < 1e-6, "{dpdu}");
    }

    #[test]
    fn spheres_turn_along_their_longitude_also_when_transformed() {
        let shape = Shape::Sphere(Sphere::new(Vec3::new(1.0, 0.0, 0.0), 1.0));
        // At the point (1, -1, 0) (direction -y from the centre) u grows toward +x.
        let dpdu = uv_tangent(&shape, 0, Vec3::new(1.0, -1.0, 0.0)).unwrap();
        assert!(dpdu.normalize().distance(Vec3::X) < 1e-6, "{dpdu}");
        // A sphere turned by 90 degrees about x: its axis is -y in the world, and at the world
        // point (0, 0, 1) (object (0, 1, 0)) the object tangent -x stays -x.
        let unit = Shape::Sphere(Sphere::new(Vec3::ZERO, 1.0));
        let turn = Affine3A::from_rotation_x(std::f32::consts::FRAC_PI_2);
        let placed = Shape::Transformed(Box::new(
            crate::shape::Transformed::new(unit, turn).unwrap(),
        ));
        let world = turn.transform_point3(Vec3::Y);
        let dpdu = uv_tangent(&placed, 0, world).unwrap();
        assert!(dpdu.normalize().distance(-Vec3::X) < 1e-5, "{dpdu}");
    }
}
