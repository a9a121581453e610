//! Triangle mesh: shared vertex positions, optional per-vertex normals and texture coordinates,
//! and triangles as triples of vertex indices. The surface is the union of the triangles
//! p = (1 - u - v) p[i0] + u p[i1] + v p[i2], u, v >= 0, u + v <= 1 (see [`Triangle`]); it is
//! rendered as individual [`Triangle`]s made by [`TriangleMesh::triangles`]. Vertices shared by
//! index stay bitwise equal through the transform, so the watertight triangle test lets no ray
//! slip through a closed mesh.
//!
//! Scene syntax, from a file (Wavefront OBJ, read by the OBJ reader, `format::obj`; a relative
//! path is relative to the scene file):
//!
//! ```yaml
//! mesh: { file: "teapot.obj", smooth: true }
//! ```
//!
//! or inline (`normals` and `uvs` optional, each one per vertex):
//!
//! ```yaml
//! mesh: {
//!   vertices: [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
//!   triangles: [[0, 1, 2]],
//!   normals: [[0, 0, 1], [0, 0, 1], [0, 0, 1]],
//!   uvs: [[0, 0], [1, 0], [0, 1]],
//!   smooth: false
//! }
//! ```
//!
//! `smooth: true` interpolates the vertex normals (area-weighted averages of the face normals
//! when the data has none); `smooth: false` shades every triangle flat.

use super::triangle::{shared_tables, VertexFields};
use super::{Triangle, TriangleAttributes};
use crate::geometry::Aabb;
use glam::{Affine3A, Mat3, Vec2, Vec3, Vec4};

/// Indexed triangles. `normals`, `uvs` and `colors` are either empty or hold one entry per
/// position.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub uvs: Vec<Vec2>,
    /// Linear RGB per vertex, read by a material whose colour is the vertex-colour texture.
    pub colors: Vec<Vec3>,
    /// Coverage (alpha) per vertex, read by an alpha-coverage pattern (glTF's COLOR_0 alpha).
    pub alphas: Vec<f32>,
    pub indices: Vec<[u32; 3]>,
}

/// The first entry whose `finite` flag is false, as an error.
fn non_finite(what: &'static str, mut finite: impl Iterator<Item = bool>) -> Result<(), MeshError> {
    match finite.position(|ok| !ok) {
        Some(index) => Err(MeshError::NonFinite { what, index }),
        None => Ok(()),
    }
}

/// Why a mesh's data is invalid.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MeshError {
    #[error(
        "triangle {triangle} uses vertex {index}, but the mesh has only {vertices} vertices \
         (indices start at 0)"
    )]
    IndexOutOfRange {
        triangle: usize,
        index: u32,
        vertices: usize,
    },
    #[error("the mesh has {found} {what}, expected none or one per vertex ({vertices})")]
    LengthMismatch {
        what: &'static str,
        found: usize,
        vertices: usize,
    },
    #[error("{what} {index} is not finite")]
    NonFinite { what: &'static str, index: usize },
}

impl TriangleMesh {
    /// Checks that every index names a vertex, that normals and uvs are absent or one per vertex,
    /// and that all values are finite.
    pub fn new(
        positions: Vec<Vec3>,
        normals: Vec<Vec3>,
        uvs: Vec<Vec2>,
        indices: Vec<[u32; 3]>,
    ) -> Result<Self, MeshError> {
        let vertices = positions.len();
        for (what, found) in [("normals", normals.len()), ("uvs", uvs.len())] {
            if found != 0 && found != vertices {
                return Err(MeshError::LengthMismatch {
                    what,
                    found,
                    vertices,
                });
            }
        }
        non_finite("position", positions.iter().map(|p| p.is_finite()))?;
        non_finite("normal", normals.iter().map(|n| n.is_finite()))?;
        non_finite("uv", uvs.iter().map(|uv| uv.is_finite()))?;
        for (triangle, corners) in indices.iter().enumerate() {
            if let Some(&index) = corners.iter().find(|&&i| i as usize >= vertices) {
                return Err(MeshError::IndexOutOfRange {
                    triangle,
                    index,
                    vertices,
                });
            }
        }
        Ok(TriangleMesh {
            positions,
            normals,
            uvs,
            colors: Vec::new(),
            alphas: Vec::new(),
            indices,
        })
    }

    /// This mesh with a colour per vertex (checked like the other attributes).
    pub fn with_colors(mut self, colors: Vec<Vec3>) -> Result<Self, MeshError> {
        if !colors.is_empty() && colors.len() != self.positions.len() {
            return Err(MeshError::LengthMismatch {
                what: "colours",
                found: colors.len(),
                vertices: self.positions.len(),
            });
        }
        non_finite("colour", colors.iter().map(|c| c.is_finite()))?;
        self.colors = colors;
        Ok(self)
    }

    /// This mesh with an alpha per vertex (checked like the other attributes).
    pub fn with_alphas(mut self, alphas: Vec<f32>) -> Result<Self, MeshError> {
        if !alphas.is_empty() && alphas.len() != self.positions.len() {
            return Err(MeshError::LengthMismatch {
                what: "alphas",
                found: alphas.len(),
                vertices: self.positions.len(),
            });
        }
        non_finite("alpha", alphas.iter().map(|a| a.is_finite()))?;
        self.alphas = alphas;
        Ok(self)
    }

    /// Object-space bounds of the vertices that triangles use (empty for no triangles).
    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(
            self.indices
                .iter()
                .flatten()
                .filter_map(|&i| self.positions.get(i as usize).copied()),
        )
    }

    /// The mesh's triangles in world space, and how many were skipped as degenerate (no area
    /// after the transform). Normals go through the inverse transpose and are renormalised; uvs
    /// are kept. `smooth: false` drops vertex normals (flat shading); `smooth: true` without
    /// normals in the data computes area-weighted vertex normals. A transform that mirrors
    /// (negative determinant) reverses each triangle's winding so that the face normal keeps its
    /// side relative to the vertex normals (outward stays outward).
    pub fn triangles(&self, world_from_object: &Affine3A, smooth: bool) -> (Vec<Triangle>, usize) {
        self.triangles_with_tangents(world_from_object, smooth, &[])
    }

    /// [`Self::triangles`] with per-vertex tangents for normal maps: `tangents` holds one per
    /// position in glTF's TANGENT convention (xyz along increasing u, w = ±1 with the
    /// bitangent w · n × t for the vertex normal n; [`Self::computed_tangents`]), or is empty.
    /// They are given only to smooth triangles (glTF ignores tangents where it shades flat):
    /// xyz mapped by the transform's linear part, w flipped by a mirror and where the vertex
    /// normal opposes the face, so that it holds against the front side
    /// ([`crate::shape::VertexTangents`]).
    pub fn triangles_with_tangents(
        &self,
        world_from_object: &Affine3A,
        smooth: bool,
        tangents: &[Vec4],
    ) -> (Vec<Triangle>, usize) {
        let positions: Vec<Vec3> = self
            .positions
            .iter()
            .map(|&p| world_from_object.transform_point3(p))
            .collect();
        let linear = Mat3::from(world_from_object.matrix3);
        let mirrored = linear.determinant() < 0.0;
        // Attributes whose length does not match (fields changed after `new`) are ignored.
        let per_vertex = |n: usize| n == positions.len() && n != 0;
        let uvs = per_vertex(self.uvs.len()).then_some(&self.uvs);
        let normals: Option<Vec<Vec3>> = if !smooth {
            None
        } else if per_vertex(self.normals.len()) {
            let normal_from_object = linear.inverse().transpose();
            Some(
                self.normals
                    .iter()
                    // A zero result is replaced by the face normal in `Triangle::with_normals`.
                    .map(|&n| (normal_from_object * n).normalize_or_zero())
                    .collect(),
            )
        } else {
            Some(self.area_weighted_normals(&positions, mirrored))
        };
        // Swapping vertices 1 and 2 reverses the winding of mirrored triangles.
        let wound = |[i0, i1, i2]: [u32; 3]| if mirrored { [i0, i2, i1] } else { [i0, i1, i2] };
        let with_tangents = normals.is_some() && per_vertex(tangents.len());
        // The attributes in tables the triangles share, unless tangents (which each triangle
        // holds against its own front side) are given.
        let table = if with_tangents {
            None
        } else {
            let corners: Vec<[u32; 3]> = self.indices.iter().map(|&c| wound(c)).collect();
            let fields = VertexFields {
                normals: normals.as_deref(),
                uvs: uvs.map(Vec::as_slice),
                colors: per_vertex(self.colors.len()).then_some(&self.colors[..]),
                alphas: per_vertex(self.alphas.len()).then_some(&self.alphas[..]),
            };
            shared_tables(positions.len(), fields, &corners)
        };
        let mut triangles = Vec::with_capacity(self.indices.len());
        let mut skipped = 0;
        for (k, &indices) in self.indices.iter().enumerate() {
            let corners = wound(indices).map(|i| i as usize);
            let made = match table.as_ref().and_then(|tables| tables.entry_of(k)) {
                Some((table, entry)) => at_corners(&positions, corners)
                    .and_then(|[p0, p1, p2]| Triangle::new(p0, p1, p2))
                    .map(|t| t.with_shared(table, entry)),
                None => self.triangle(&positions, normals.as_deref(), uvs, corners),
            };
            let Some(mut triangle) = made else {
                skipped += 1;
                continue;
            };
            if let (Some(normals), true) = (&normals, with_tangents) {
                triangle =
                    with_front_tangents(triangle, world_from_object, normals, tangents, corners);
            }
            triangles.push(triangle);
        }
        (triangles, skipped)
    }

    /// Per-vertex tangents from the texture coordinates (None without uvs): each triangle adds
    /// its unit dP/du and dP/dv weighted by its area to its corners; at each vertex the summed
    /// dP/du made perpendicular to the vertex normal (the data's, else the area-weighted one) is
    /// the tangent, and w = ±1 says on which side of n × t the summed dP/dv lies. This is the
    /// usual accumulation (Lengyel's), not MikkTSpace: vertices are not split where the uv
    /// mapping mirrors, so tangents there are averaged across the seam.
    pub fn computed_tangents(&self) -> Option<Vec<Vec4>> {
        let count = self.positions.len();
        if self.uvs.len() != count || count == 0 {
            return None;
        }
        let normals = if self.normals.len() == count {
            self.normals.clone()
        } else {
            self.area_weighted_normals(&self.positions, false)
        };
        let mut along_u = vec![Vec3::ZERO; count];
        let mut along_v = vec![Vec3::ZERO; count];
        for corners in &self.indices {
            let [i0, i1, i2] = corners.map(|i| i as usize);
            let (Some(&p0), Some(&p1), Some(&p2)) = (
                self.positions.get(i0),
                self.positions.get(i1),
                self.positions.get(i2),
            ) else {
                continue;
            };
            // In range: the positions are, and there are as many uvs.
            let uvs = [self.uvs[i0], self.uvs[i1], self.uvs[i2]];
            let (e1, e2) = (p1 - p0, p2 - p0);
            let (d1, d2) = (uvs[1] - uvs[0], uvs[2] - uvs[0]);
            let determinant = d1.x * d2.y - d1.y * d2.x;
            if !(determinant.abs() > 1e-12) {
                continue; // collinear uvs: no directions
            }
            // Solving e = dP/du du + dP/dv dv for both edges.
            let dpdu = (e1 * d2.y - e2 * d1.y) / determinant;
            let dpdv = (e2 * d1.x - e1 * d2.x) / determinant;
            let area = 0.5 * (p1 - p0).cross(p2 - p0).length();
            for i in [i0, i1, i2] {
                along_u[i] += dpdu.normalize_or_zero() * area;
                along_v[i] += dpdv.normalize_or_zero() * area;
            }
        }
        Some(
            (0..count)
                .map(|i| {
                    let n = normals[i];
                    let t = (along_u[i] - n * n.dot(along_u[i])).normalize_or_zero();
                    let t = if t == Vec3::ZERO {
                        n.any_orthonormal_vector()
                    } else {
                        t
                    };
                    let w = if n.cross(t).dot(along_v[i]) < 0.0 {
                        -1.0
                    } else {
                        1.0
                    };
                    t.extend(w)
                })
                .collect(),
        )
    }

    /// One triangle from world-space data; None when an index is out of range or it has no area.
    fn triangle(
        &self,
        positions: &[Vec3],
        normals: Option<&[Vec3]>,
        uvs: Option<&Vec<Vec2>>,
        corners: [usize; 3],
    ) -> Option<Triangle> {
        let gather = |data: &[Vec3]| at_corners(data, corners);
        let [p0, p1, p2] = gather(positions)?;
        let triangle = Triangle::new(p0, p1, p2)?;
        // Every field at once: the triangle's block is packed once.
        let per_vertex = |len: usize| len == positions.len();
        Some(
            triangle.with_attributes(TriangleAttributes {
                normals: normals.and_then(gather),
                uvs: uvs.and_then(|uvs| at_corners(uvs, corners)),
                colors: per_vertex(self.colors.len())
                    .then(|| gather(&self.colors))
                    .flatten(),
                alphas: per_vertex(self.alphas.len())
                    .then(|| at_corners(&self.alphas, corners))
                    .flatten(),
                tangents: None,
            }),
        )
    }
}

/// The values of `data` at a triangle's three corners; None where one is missing.
fn at_corners<T: Copy>(data: &[T], corners: [usize; 3]) -> Option<[T; 3]> {
    Some([
        *data.get(corners[0])?,
        *data.get(corners[1])?,
        *data.get(corners[2])?,
    ])
}

/// `triangle` (made from `corners`, already reordered for a mirror) with its corners' tangents
/// in world space, w taken against the triangle's front side.
fn with_front_tangents(
    triangle: Triangle,
    world_from_object: &Affine3A,
    normals: &[Vec3],
    tangents: &[Vec4],
    corners: [usize; 3],
) -> Triangle {
    let mirror = if world_from_object.matrix3.determinant() < 0.0 {
        -1.0
    } else {
        1.0
    };
    let face = triangle.face_normal();
    let mut front = [Vec4::ZERO; 3];
    for (slot, &corner) in front.iter_mut().zip(&corners) {
        let (Some(t), Some(n)) = (tangents.get(corner), normals.get(corner)) else {
            return triangle;
        };
        let side = if n.dot(face) < 0.0 { -1.0 } else { 1.0 };
        let w = if t.w < 0.0 { -1.0 } else { 1.0 };
        *slot = world_from_object
            .transform_vector3(t.truncate())
            .extend(w * mirror * side);
    }
    triangle.with_tangents(front)
}

impl TriangleMesh {
    /// Vertex normals as sums of the (world-space) face normals of the triangles around each
    /// vertex weighted by their areas: the cross product's length is twice the area. Faces are
    /// oriented as their final winding says (reversed when `mirrored`); a vertex with no area
    /// around it gets a zero normal.
    fn area_weighted_normals(&self, positions: &[Vec3], mirrored: bool) -> Vec<Vec3> {
        let mut sums = vec![Vec3::ZERO; positions.len()];
        for corners in &self.indices {
            let [i0, i1, i2] = corners.map(|i| i as usize);
            let (Some(&p0), Some(&p1), Some(&p2)) =
                (positions.get(i0), positions.get(i1), positions.get(i2))
            else {
                continue;
            };
            let weighted = (p1 - p0).cross(p2 - p0) * if mirrored { -1.0 } else { 1.0 };
            for i in [i0, i1, i2] {
                sums[i] += weighted;
            }
        }
        sums.into_iter().map(Vec3::normalize_or_zero).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Ray;
    use crate::rng::Rng;
    use glam::Quat;

    /// The cube [-1, 1]^3 with 8 shared corners (corner i has x, y, z = -1 or 1 from bits 0, 1,
    /// 2 of i) and 12 outward-wound triangles.
    fn cube() -> TriangleMesh {
        let positions = (0..8)
            .map(|i| {
                let bit = |b: u32| if i >> b & 1 == 1 { 1.0 } else { -1.0 };
                Vec3::new(bit(0), bit(1), bit(2))
            })
            .collect();
        let indices = vec![
            [0, 2, 3],
            [0, 3, 1], // z = -1
            [4, 5, 7],
            [4, 7, 6], // z = 1
            [0, 1, 5],
            [0, 5, 4], // y = -1
            [2, 6, 7],
            [2, 7, 3], // y = 1
            [0, 4, 6],
            [0, 6, 2], // x = -1
            [1, 3, 7],
            [1, 7, 5], // x = 1
        ];
        TriangleMesh::new(positions, vec![], vec![], indices).unwrap()
    }

    fn quad(normals: Vec<Vec3>, uvs: Vec<Vec2>) -> Result<TriangleMesh, MeshError> {
        let positions = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        TriangleMesh::new(positions, normals, uvs, vec![[0, 1, 2], [0, 2, 3]])
    }

    #[test]
    fn validation_reports_the_first_problem() {
        assert!(quad(vec![], vec![]).is_ok());
        assert!(quad(vec![Vec3::Z; 4], vec![Vec2::ZERO; 4]).is_ok());
        assert_eq!(
            quad(vec![Vec3::Z; 3], vec![]),
            Err(MeshError::LengthMismatch {
                what: "normals",
                found: 3,
                vertices: 4
            })
        );
        assert_eq!(
            quad(vec![], vec![Vec2::ZERO; 5]),
            Err(MeshError::LengthMismatch {
                what: "uvs",
                found: 5,
                vertices: 4
            })
        );
        let mut normals = vec![Vec3::Z; 4];
        normals[2] = Vec3::new(0.0, f32::INFINITY, 1.0);
        assert_eq!(
            quad(normals, vec![]),
            Err(MeshError::NonFinite {
                what: "normal",
                index: 2
            })
        );
        let mut uvs = vec![Vec2::ZERO; 4];
        uvs[3].y = f32::NAN;
        assert_eq!(
            quad(vec![], uvs),
            Err(MeshError::NonFinite {
                what: "uv",
                index: 3
            })
        );
        let nan = TriangleMesh::new(vec![Vec3::ZERO, Vec3::NAN, Vec3::X], vec![], vec![], vec![]);
        assert_eq!(
            nan,
            Err(MeshError::NonFinite {
                what: "position",
                index: 1
            })
        );
        let out = TriangleMesh::new(
            vec![Vec3::ZERO; 3],
            vec![],
            vec![],
            vec![[0, 1, 2], [2, 3, 0]],
        );
        assert_eq!(
            out,
            Err(MeshError::IndexOutOfRange {
                triangle: 1,
                index: 3,
                vertices: 3
            })
        );
        let message = out.unwrap_err().to_string();
        assert!(
            message.contains("triangle 1 uses vertex 3") && message.contains("only 3"),
            "{message}"
        );
    }

    #[test]
    fn bounds_cover_the_used_vertices() {
        assert_eq!(cube().bounds(), Aabb::new(Vec3::splat(-1.0), Vec3::ONE));
        // An unused far vertex does not count.
        let mut mesh = cube();
        mesh.positions.push(Vec3::splat(100.0));
        assert_eq!(mesh.bounds(), Aabb::new(Vec3::splat(-1.0), Vec3::ONE));
        assert!(TriangleMesh::default().bounds().is_empty());
    }

    #[test]
    fn flat_triangles_keep_positions_uvs_and_face_outward() {
        let mesh = cube();
        let (triangles, skipped) = mesh.triangles(&Affine3A::IDENTITY, false);
        assert_eq!((triangles.len(), skipped), (12, 0));
        for (t, corners) in triangles.iter().zip(&mesh.indices) {
            assert_eq!(t.vertices(), corners.map(|i| mesh.positions[i as usize]));
            assert!(t.attributes().is_none(), "flat and no uvs");
            // Outward: the face normal points away from the centre.
            assert!(t.face_normal().dot(t.v0() + t.v1() + t.v2()) > 0.0);
        }
        let uvs = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ];
        let (triangles, _) = quad(vec![Vec3::Z; 4], uvs.clone())
            .unwrap()
            .triangles(&Affine3A::IDENTITY, false);
        assert!(
            triangles.iter().all(|t| t.normals().is_none()),
            "smooth: false drops normals"
        );
        assert_eq!(triangles[1].uvs(), Some([uvs[0], uvs[2], uvs[3]]));
    }

    #[test]
    fn degenerate_triangles_are_skipped_and_counted() {
        let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::X * 2.0];
        // A repeated index and three collinear points have no area.
        let indices = vec![[0, 1, 2], [0, 0, 2], [0, 1, 3], [2, 1, 0]];
        let mesh = TriangleMesh::new(positions, vec![], vec![], indices).unwrap();
        let (triangles, skipped) = mesh.triangles(&Affine3A::IDENTITY, true);
        assert_eq!((triangles.len(), skipped), (2, 2));
        // Flattening the cube onto z = 0 collapses the 8 side triangles to segments; the 4 of the
        // faces z = -1 and z = 1 keep their area.
        let flatten = Affine3A::from_scale(Vec3::new(1.0, 1.0, 0.0));
        let (triangles, skipped) = cube().triangles(&flatten, false);
        assert_eq!((triangles.len(), skipped), (4, 8));
        // Indices broken after validation are skipped, not a panic.
        let mut broken = cube();
        broken.indices[3] = [0, 1, 99];
        broken.normals = vec![Vec3::Z; 2];
        let (triangles, skipped) = broken.triangles(&Affine3A::IDENTITY, true);
        assert_eq!((triangles.len(), skipped), (11, 1));
    }

    #[test]
    fn transform_moves_points_and_normals_by_the_inverse_transpose() {
        // A tilted plane z = x through the origin, normal (-1, 0, 1) / sqrt 2, under a
        // non-uniform scale, a rotation and a shift. Normals must stay perpendicular to the
        // transformed surface, which a plain linear map of the normal would break.
        let n = Vec3::new(-1.0, 0.0, 1.0).normalize();
        let positions = [
            Vec3::ZERO,
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        let mesh =
            TriangleMesh::new(positions.to_vec(), vec![n; 3], vec![], vec![[0, 1, 2]]).unwrap();
        let transform = Affine3A::from_scale_rotation_translation(
            Vec3::new(3.0, 0.5, 1.0),
            Quat::from_axis_angle(Vec3::new(1.0, 2.0, 0.5).normalize(), 0.7),
            Vec3::new(10.0, -2.0, 5.0),
        );
        let (triangles, _) = mesh.triangles(&transform, true);
        let t = &triangles[0];
        assert_eq!(
            t.vertices(),
            positions.map(|p| transform.transform_point3(p))
        );
        let normal = t.normals().unwrap()[0];
        assert!((normal.length() - 1.0).abs() < 1e-5);
        for edge in [t.v1() - t.v0(), t.v2() - t.v0()] {
            assert!(
                normal.dot(edge.normalize()).abs() < 1e-5,
                "{}",
                normal.dot(edge)
            );
        }
        // Same side as the transformed face normal (no mirror here).
        assert!((normal - t.face_normal()).length() < 1e-5);
    }

    #[test]
    fn mirroring_keeps_faces_outward_and_attributes_on_their_vertices() {
        let mut mesh = cube();
        mesh.uvs = (0..8).map(|i| Vec2::new(i as f32, 0.0)).collect();
        let mirror = Affine3A::from_scale(Vec3::new(-2.0, 1.0, 1.0));
        for smooth in [false, true] {
            let (triangles, _) = mesh.triangles(&mirror, smooth);
            for (t, corners) in triangles.iter().zip(&mesh.indices) {
                assert!(
                    t.face_normal().dot(t.v0() + t.v1() + t.v2()) > 0.0,
                    "inward face"
                );
                // Vertices 1 and 2 swapped, each with its own uv.
                let expected = [corners[0], corners[2], corners[1]];
                assert_eq!(
                    t.vertices(),
                    expected.map(|i| mirror.transform_point3(mesh.positions[i as usize]))
                );
                assert_eq!(t.uvs(), Some(expected.map(|i| Vec2::new(i as f32, 0.0))));
                if smooth {
                    // Computed normals point outward too: along the corner's direction.
                    for (n, v) in t.normals().unwrap().iter().zip(t.vertices()) {
                        assert!(n.dot(v.normalize()) > 0.5, "{n} at {v}");
                    }
                }
            }
        }
    }

    /// The bitangent a triangle's tangent implies at its front side: w · n × t.
    fn bitangent(t: &Triangle) -> Vec3 {
        let tangent = t.tangent_at(0.2, 0.3).unwrap();
        let n = t.face_normal();
        tangent.w * n.cross(tangent.truncate().normalize())
    }

    #[test]
    fn computed_tangents_follow_u_and_their_sign_follows_v() {
        // The quad in z = 0 with u = x, v = y: t = +x and the bitangent n × t = +y is dP/dv,
        // so w = +1. With u = 1 - x, t = -x, and n × t = -y opposes dP/dv = +y: w = -1.
        let upright = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ];
        let mesh = quad(vec![Vec3::Z; 4], upright.clone()).unwrap();
        for t in mesh.computed_tangents().unwrap() {
            assert!((t - Vec4::new(1.0, 0.0, 0.0, 1.0)).length() < 1e-6, "{t}");
        }
        let flipped: Vec<Vec2> = upright
            .iter()
            .map(|uv| Vec2::new(1.0 - uv.x, uv.y))
            .collect();
        let mesh = quad(vec![Vec3::Z; 4], flipped).unwrap();
        let tangents = mesh.computed_tangents().unwrap();
        for t in &tangents {
            assert!(
                (*t - Vec4::new(-1.0, 0.0, 0.0, -1.0)).length() < 1e-6,
                "{t}"
            );
        }
        // Whatever the placement, the triangles' bitangent is dP/dv's direction in world space
        // and the tangent dP/du's: a mirror and a rotation move both with the surface.
        for transform in [
            Affine3A::IDENTITY,
            Affine3A::from_scale(Vec3::new(-1.0, 1.0, 1.0)),
            Affine3A::from_scale_rotation_translation(
                Vec3::new(2.0, -0.5, 1.0),
                Quat::from_axis_angle(Vec3::new(0.2, 1.0, -0.4).normalize(), 0.9),
                Vec3::ONE,
            ),
        ] {
            let (triangles, _) = mesh.triangles_with_tangents(&transform, true, &tangents);
            let dpdv = transform.transform_vector3(Vec3::Y).normalize();
            let dpdu = transform.transform_vector3(-Vec3::X).normalize();
            for t in &triangles {
                let b = bitangent(t);
                assert!((b - dpdv).length() < 1e-5, "{b} vs {dpdv}");
                let tangent = t.tangent_at(0.2, 0.3).unwrap().truncate().normalize();
                assert!((tangent - dpdu).length() < 1e-5, "{tangent} vs {dpdu}");
            }
        }
        // Flat triangles get none (glTF's rule), nor do meshes without uvs.
        let (flat, _) = mesh.triangles_with_tangents(&Affine3A::IDENTITY, false, &tangents);
        assert!(flat.iter().all(|t| t.tangent_at(0.2, 0.2).is_none()));
        assert!(quad(vec![], vec![]).unwrap().computed_tangents().is_none());
    }

    #[test]
    fn a_vertex_normal_against_the_winding_flips_the_stored_handedness() {
        // Normals -z on a quad wound toward +z: the shading side is the face's (+z), so the
        // stored w is negated to keep the bitangent where the data put it (+y for w = -1 with
        // n = -z, t = +x: -1 · (-z × x) = +y).
        let uvs = vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y];
        let mesh = quad(vec![-Vec3::Z; 4], uvs).unwrap();
        let given = vec![Vec4::new(1.0, 0.0, 0.0, -1.0); 4];
        let (triangles, _) = mesh.triangles_with_tangents(&Affine3A::IDENTITY, true, &given);
        for t in &triangles {
            assert_eq!(t.tangent_at(0.1, 0.1).unwrap().w, 1.0);
            assert!((bitangent(t) - Vec3::Y).length() < 1e-6);
        }
    }

    #[test]
    fn computed_normals_are_area_weighted() {
        // The origin is shared by a triangle of area 2 in the plane z = 0 (normal +z) and one of
        // area 0.5 in the plane x = 0 (normal +x): its normal is (0.5 x + 2 z) normalised.
        let positions = vec![
            Vec3::ZERO,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
        ];
        let mesh =
            TriangleMesh::new(positions, vec![], vec![], vec![[0, 1, 2], [0, 3, 4]]).unwrap();
        let (triangles, _) = mesh.triangles(&Affine3A::IDENTITY, true);
        let expected = Vec3::new(0.5, 0.0, 2.0).normalize();
        assert!((triangles[0].normals().unwrap()[0] - expected).length() < 1e-6);
        assert!((triangles[1].normals().unwrap()[0] - expected).length() < 1e-6);
        // Vertices of one triangle only get its face normal.
        assert!((triangles[0].normals().unwrap()[1] - Vec3::Z).length() < 1e-6);
        assert!((triangles[1].normals().unwrap()[2] - Vec3::X).length() < 1e-6);
        // At a cube corner each of the three faces adds the area of one or both of its triangles
        // (2 or 4), so the normal is (±a, ±b, ±c) with a, b, c in {2, 4}: within 20 degrees of
        // the corner's diagonal (cosine at least 8 / sqrt(24 * 3) = 0.94), never along an axis.
        let (triangles, _) = cube().triangles(&Affine3A::IDENTITY, true);
        for t in &triangles {
            for (n, v) in t.normals().unwrap().iter().zip(t.vertices()) {
                let cosine = n.dot(v.normalize());
                assert!(cosine > 0.94 && n.abs().min_element() > 0.3, "{n} at {v}");
            }
        }
    }

    #[test]
    fn transformed_closed_mesh_has_no_holes() {
        // Shared corners go through the transform once, so the watertight triangle test sees
        // bitwise-equal vertices: rays from inside aimed at the corners and along the edges all
        // leave through some triangle.
        let transform = Affine3A::from_scale_rotation_translation(
            Vec3::new(1.7, 0.3, 2.9),
            Quat::from_axis_angle(Vec3::new(0.3, -1.0, 0.2).normalize(), 1.1),
            Vec3::new(-3.3, 7.1, 0.9),
        );
        let mesh = cube();
        let (triangles, _) = mesh.triangles(&transform, false);
        let corners: Vec<Vec3> = mesh
            .positions
            .iter()
            .map(|&p| transform.transform_point3(p))
            .collect();
        let mut rng = Rng::new(77, 0);
        let mut rays = 0;
        for _ in 0..100 {
            let origin =
                transform.transform_point3(rng.in_box(Vec3::splat(-0.9), Vec3::splat(0.9)));
            let mut targets = corners.clone();
            for t in &triangles {
                for (a, b) in [(t.v0(), t.v1()), (t.v1(), t.v2()), (t.v2(), t.v0())] {
                    targets.push(a.lerp(b, rng.next_f32()));
                }
            }
            for target in targets {
                let ray = Ray::new(origin, (target - origin).normalize());
                rays += 1;
                assert!(
                    triangles.iter().any(|t| t.intersect(&ray).is_some()),
                    "{ray:?}"
                );
            }
        }
        assert!(rays > 4000);
    }
}
