//! Planar polygon with any number of vertices, convex or not (the SPD gears have 144-vertex concave
//! faces). The plane normal comes from all vertices by Newell's method; the inside test drops the
//! normal's largest coordinate and counts edge crossings in 2-D, valid for any simple polygon.

use super::{LocalHit, Surface};
use crate::geometry::{Aabb, Ray};
use glam::{Vec2, Vec3, Vec4};

/// Kept small, as the SPD's floors and gear teeth are thousands of quadrilaterals: 64 bytes
/// beside the vertices and their projections (the box is found from the vertices when asked,
/// which the tree's build does once; the bands are boxed, as few polygons have them).
#[derive(Clone, Debug)]
pub struct Polygon {
    pub normal: Vec3,
    pub distance: f32,
    /// The two coordinates kept for the 2-D inside test.
    axes: [u8; 2],
    points: Box<[Vec2]>,
    vertices: Box<[Vec3]>,
    /// For polygons with many vertices, the edges grouped by horizontal band.
    bands: Option<Box<Bands>>,
}

const _: () = assert!(std::mem::size_of::<Polygon>() == 64);

/// Polygons with more vertices than this get a band index for the inside test.
const BANDED_VERTICES: usize = 12;

/// The edges of a polygon grouped into horizontal bands of its 2-D projection: the crossing test
/// for a point need only look at the edges whose y-range meets the point's band. (The test is
/// the same; the index just skips edges that cannot cross the point's horizontal line.)
#[derive(Clone, Debug)]
struct Bands {
    low: f32,
    scale: f32,
    count: usize,
    /// Band k's edges are `edges[offsets[k]..offsets[k + 1]]`; edge i runs from point i - 1 to i.
    offsets: Vec<u32>,
    edges: Vec<u32>,
}

impl Bands {
    fn new(points: &[Vec2]) -> Bands {
        let count = points.len();
        let (low, high) = points
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(l, h), p| {
                (l.min(p.y), h.max(p.y))
            });
        let scale = if high > low {
            count as f32 / (high - low)
        } else {
            0.0
        };
        let mut bands = Bands {
            low,
            scale,
            count,
            offsets: vec![0; count + 1],
            edges: Vec::new(),
        };
        let ranges: Vec<(usize, usize)> = (0..count)
            .map(|i| {
                let a = points[(i + count - 1) % count];
                let b = points[i];
                (bands.band(a.y.min(b.y)), bands.band(a.y.max(b.y)))
            })
            .collect();
        // Count, then fill (a counting sort of edges into bands).
        for &(first, last) in &ranges {
            for k in first..=last {
                bands.offsets[k + 1] += 1;
            }
        }
        for k in 0..count {
            bands.offsets[k + 1] += bands.offsets[k];
        }
        let mut fill = bands.offsets.clone();
        bands.edges = vec![0; bands.offsets[count] as usize];
        for (i, &(first, last)) in ranges.iter().enumerate() {
            for next in &mut fill[first..=last] {
                bands.edges[*next as usize] = i as u32;
                *next += 1;
            }
        }
        bands
    }

    /// The band of height y, clamped; monotonic in y, so an edge's bands cover its y-range.
    #[inline]
    fn band(&self, y: f32) -> usize {
        let k = (y - self.low) * self.scale;
        if k > 0.0 {
            (k as usize).min(self.count - 1)
        } else {
            0
        }
    }
}

/// Newell's method: the polygon's area-weighted normal from all its vertices (robust to repeated
/// or collinear leading vertices). Its length is twice the area.
pub fn newell_normal(vertices: &[Vec3]) -> Vec3 {
    let mut n = Vec3::ZERO;
    for (i, a) in vertices.iter().enumerate() {
        let b = vertices[(i + 1) % vertices.len()];
        n += Vec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    n
}

impl Polygon {
    /// None for fewer than 3 vertices or no area (the caller warns).
    pub fn new(vertices: Vec<Vec3>) -> Option<Self> {
        if vertices.len() < 3 {
            return None;
        }
        let newell = newell_normal(&vertices);
        let bounds = Aabb::from_points(vertices.iter().copied());
        let scale = bounds.extent().max_element();
        // Area relative to the polygon's size: no area means a line or a point.
        if !(newell.length() > 1e-12 * scale * scale) || !newell.is_finite() {
            return None;
        }
        let normal = newell.normalize();
        let centroid = vertices.iter().copied().sum::<Vec3>() / vertices.len() as f32;
        let a = normal.abs();
        let axes: [u8; 2] = if a.x >= a.y && a.x >= a.z {
            [1, 2]
        } else if a.y >= a.z {
            [2, 0]
        } else {
            [0, 1]
        };
        let points: Box<[Vec2]> = vertices
            .iter()
            .map(|v| Vec2::new(v[axes[0] as usize], v[axes[1] as usize]))
            .collect();
        let bands = (points.len() > BANDED_VERTICES).then(|| Box::new(Bands::new(&points)));
        Some(Polygon {
            normal,
            distance: normal.dot(centroid),
            axes,
            points,
            vertices: vertices.into_boxed_slice(),
            bands,
        })
    }

    /// The vertices, in order.
    pub fn vertices(&self) -> &[Vec3] {
        &self.vertices
    }

    /// Crossing-number test of the point (x, y) in the projected polygon.
    #[inline]
    fn contains(&self, x: f32, y: f32) -> bool {
        let Some(bands) = &self.bands else {
            if let [a, b, c, d] = *self.points {
                return contains_quadrilateral([a, b, c, d], x, y);
            }
            return self.contains_all_edges(x, y);
        };
        let k = bands.band(y);
        let n = self.points.len();
        let mut inside = false;
        for &edge in &bands.edges[bands.offsets[k] as usize..bands.offsets[k + 1] as usize] {
            let current = self.points[edge as usize];
            let previous = self.points[(edge as usize + n - 1) % n];
            if (current.y > y) != (previous.y > y) {
                let crossing = current.x
                    + (y - current.y) * (previous.x - current.x) / (previous.y - current.y);
                if x < crossing {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// The crossing test over every edge.
    #[inline]
    fn contains_all_edges(&self, x: f32, y: f32) -> bool {
        let mut inside = false;
        let mut previous = self.points[self.points.len() - 1];
        for &current in &self.points {
            if (current.y > y) != (previous.y > y) {
                let crossing = current.x
                    + (y - current.y) * (previous.x - current.x) / (previous.y - current.y);
                if x < crossing {
                    inside = !inside;
                }
            }
            previous = current;
        }
        inside
    }

    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<LocalHit> {
        let denominator = self.normal.dot(ray.direction);
        if denominator == 0.0 {
            return None;
        }
        let t = (self.distance - self.normal.dot(ray.origin)) / denominator;
        if !(t > ray.t_min && t < ray.t_max) {
            return None;
        }
        let p = ray.at(t);
        self.contains(p[self.axes[0] as usize], p[self.axes[1] as usize])
            .then_some(LocalHit::at(t))
    }

    pub fn surface(&self, ray: &Ray, hit: &LocalHit) -> Surface {
        let point = ray.at(hit.t);
        // Remove the error along the normal so the point lies on the plane.
        let point = point - self.normal * (self.normal.dot(point) - self.distance);
        let uv = Vec2::new(point[self.axes[0] as usize], point[self.axes[1] as usize]);
        Surface {
            point,
            geometric_normal: self.normal,
            shading_normal: self.normal,
            uv,
        }
    }

    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(self.vertices.iter().copied())
    }
}

/// [`Polygon::contains_all_edges`] of a quadrilateral (the SPD's floors and gear teeth), its four
/// edges in the four lanes at once: lane i is the edge from point i - 1 to point i, each lane
/// doing the loop's operations in the loop's order, so the answer is the loop's, bit for bit (a
/// lane whose edge does not straddle y may divide by zero; its answer is not counted).
#[inline]
fn contains_quadrilateral(points: [Vec2; 4], x: f32, y: f32) -> bool {
    let [a, b, c, d] = points;
    let (current_x, current_y) = (Vec4::new(a.x, b.x, c.x, d.x), Vec4::new(a.y, b.y, c.y, d.y));
    let (previous_x, previous_y) = (Vec4::new(d.x, a.x, b.x, c.x), Vec4::new(d.y, a.y, b.y, c.y));
    let y = Vec4::splat(y);
    let straddles = current_y.cmpgt(y) ^ previous_y.cmpgt(y);
    let crossing =
        current_x + (y - current_y) * (previous_x - current_x) / (previous_y - current_y);
    let left = Vec4::splat(x).cmplt(crossing);
    (straddles & left).bitmask().count_ones() & 1 == 1
}

/// The shapes for a polygon as NFF and the native format both define it: three vertices make a
/// triangle; with vertex normals (a patch) more than three make a fan of smooth triangles;
/// otherwise a polygon. Empty when it has no area.
pub fn polygon_shapes(vertices: Vec<Vec3>, normals: Vec<Vec3>) -> Vec<super::Shape> {
    let mut shapes = Vec::new();
    polygon_shapes_into(&vertices, &normals, |shape| shapes.push(shape));
    shapes
}

/// [`polygon_shapes`], handing each shape to `emit` (a reader adds them where they go, with no
/// vector per polygon).
#[inline]
pub fn polygon_shapes_into(
    vertices: &[Vec3],
    normals: &[Vec3],
    mut emit: impl FnMut(super::Shape),
) {
    polygon_parts_into(vertices, normals, |shape, corner_normals| {
        emit(match (shape, corner_normals) {
            (super::Shape::Triangle(t), Some(n)) => super::Shape::Triangle(t.with_normals(n)),
            (shape, _) => shape,
        })
    });
}

/// [`polygon_shapes_into`] with a smooth triangle's vertex normals handed over beside it, the
/// triangle itself flat: a reader that makes many gives them to a [`super::SharedVertices`].
#[inline]
pub fn polygon_parts_into(
    vertices: &[Vec3],
    normals: &[Vec3],
    mut emit: impl FnMut(super::Shape, Option<[Vec3; 3]>),
) {
    use super::{Shape, Triangle};
    if vertices.len() == 3 {
        if let Some(t) = Triangle::new(vertices[0], vertices[1], vertices[2]) {
            let corner_normals = (normals.len() == 3).then(|| [normals[0], normals[1], normals[2]]);
            emit(Shape::Triangle(t), corner_normals);
        }
        return;
    }
    if !normals.is_empty() {
        // A patch with more than three vertices: a fan of smooth triangles (the SPD has none).
        for i in 1..vertices.len().saturating_sub(1) {
            if let (Some(t), Some(&n), Some(&next)) = (
                Triangle::new(vertices[0], vertices[i], vertices[i + 1]),
                normals.get(i),
                normals.get(i + 1),
            ) {
                emit(Shape::Triangle(t), Some([normals[0], n, next]));
            }
        }
        return;
    }
    if let Some(p) = Polygon::new(vertices.to_vec()) {
        emit(Shape::Polygon(Box::new(p)), None);
    }
}

impl Polygon {
    /// Bytes this polygon holds on the heap (vertices, projected points, edge bands), for the
    /// memory estimate.
    pub(crate) fn heap_bytes(&self) -> usize {
        use std::mem::size_of_val;
        size_of_val(self)
            + size_of_val(&*self.points)
            + size_of_val(&*self.vertices)
            + self.bands.as_ref().map_or(0, |b| {
                size_of_val(&**b)
                    + size_of_val(b.offsets.as_slice())
                    + size_of_val(b.edges.as_slice())
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::shape::testing::random_in_box;

    fn down(x: f32, y: f32) -> Ray {
        Ray::new(Vec3::new(x, y, 1.0), -Vec3::Z)
    }

    #[test]
    fn quadrilaterals_four_edges_at_once_are_the_loop_bit_for_bit() {
        // Convex, concave and self-crossing quadrilaterals, some with equal coordinates, and
        // points on their vertices' coordinates, between them, outside and not a number.
        let mut rng = Rng::new(41, 7);
        let grid = |rng: &mut Rng| (rng.next_u32() % 5) as f32 * 0.5;
        for round in 0..20_000 {
            let points: [Vec2; 4] = std::array::from_fn(|_| {
                if round % 2 == 0 {
                    Vec2::new(grid(&mut rng), grid(&mut rng))
                } else {
                    Vec2::new(rng.next_f32() * 4.0 - 2.0, rng.next_f32() * 4.0 - 2.0)
                }
            });
            let polygon = Polygon {
                normal: Vec3::Z,
                distance: 0.0,
                axes: [0, 1],
                points: points.into(),
                vertices: points.map(|p| p.extend(0.0)).into(),
                bands: None,
            };
            for k in 0..12 {
                let (x, y) = match k {
                    0..=3 => (points[k].x, points[(k + 1) % 4].y),
                    4 => (f32::NAN, 0.5),
                    5 => (0.5, f32::NAN),
                    _ => (grid(&mut rng) + 0.25 * (k % 2) as f32, grid(&mut rng)),
                };
                assert_eq!(
                    contains_quadrilateral(points, x, y),
                    polygon.contains_all_edges(x, y),
                    "{points:?} at ({x}, {y})"
                );
            }
        }
    }

    #[test]
    fn square_hit_miss_parallel_and_orientation() {
        let p = Polygon::new(vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y]).unwrap();
        assert!(
            (p.normal - Vec3::Z).length() < 1e-6,
            "counter-clockwise seen from +z faces +z"
        );
        let hit = p.intersect(&down(0.5, 0.5)).unwrap();
        assert!((hit.t - 1.0).abs() < 1e-6);
        assert!(p.intersect(&down(1.5, 0.5)).is_none());
        assert!(p
            .intersect(&Ray::new(Vec3::new(0.5, 0.5, 1.0), Vec3::X))
            .is_none());
        assert!(
            p.intersect(&Ray::new(Vec3::new(0.5, 0.5, 1.0), Vec3::Z))
                .is_none(),
            "behind"
        );
    }

    #[test]
    fn concave_polygon_notch_is_empty() {
        // A "U": the notch between the arms must be a miss (fan triangulation gets this wrong).
        let u = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(3.0, 0.0, 0.0),
            Vec3::new(3.0, 3.0, 0.0),
            Vec3::new(2.0, 3.0, 0.0),
            Vec3::new(2.0, 1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(1.0, 3.0, 0.0),
            Vec3::new(0.0, 3.0, 0.0),
        ];
        let p = Polygon::new(u).unwrap();
        assert!(p.intersect(&down(1.5, 2.0)).is_none(), "notch");
        assert!(p.intersect(&down(0.5, 2.0)).is_some(), "left arm");
        assert!(p.intersect(&down(2.5, 2.0)).is_some(), "right arm");
        assert!(p.intersect(&down(1.5, 0.5)).is_some(), "base");
    }

    #[test]
    fn banded_test_agrees_with_the_full_edge_loop_on_a_gear() {
        // A 144-vertex gear outline (concave), like the SPD gears' faces.
        let mut rng = Rng::new(8, 0);
        let n = 144;
        let vertices: Vec<Vec3> = (0..n)
            .map(|i| {
                let a = i as f32 / n as f32 * std::f32::consts::TAU;
                let r = if (i / 2) % 2 == 0 { 1.0 } else { 0.8 };
                Vec3::new(r * a.cos(), 0.3, r * a.sin())
            })
            .collect();
        let p = Polygon::new(vertices).unwrap();
        assert!(p.bands.is_some());
        let mut inside = 0;
        for _ in 0..20000 {
            let q = random_in_box(&mut rng, Vec3::splat(-1.1), Vec3::splat(1.1));
            let (x, y) = (q[p.axes[0] as usize], q[p.axes[1] as usize]);
            assert_eq!(p.contains(x, y), p.contains_all_edges(x, y), "at {x} {y}");
            inside += p.contains(x, y) as usize;
        }
        assert!(inside > 5000, "{inside}");
        // Points exactly on vertex heights, where band edges meet.
        for v in &p.points {
            assert_eq!(
                p.contains(v.x * 0.5, v.y),
                p.contains_all_edges(v.x * 0.5, v.y)
            );
        }
    }

    #[test]
    fn degenerate_polygons_are_rejected_and_repeated_vertices_tolerated() {
        assert!(
            Polygon::new(vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0]).is_none(),
            "collinear"
        );
        assert!(Polygon::new(vec![Vec3::ZERO, Vec3::X]).is_none());
        // Repeated leading vertex: the first three vertices alone would give no normal.
        let p = Polygon::new(vec![Vec3::ZERO, Vec3::ZERO, Vec3::X, Vec3::Y]).unwrap();
        assert!((p.normal - Vec3::Z).length() < 1e-6);
    }

    #[test]
    fn random_star_polygon_against_triangle_fan_from_its_kernel() {
        // A star-shaped polygon (concave) is the union of triangles from its centre: compare.
        let mut rng = Rng::new(3, 0);
        let n = 24;
        let vertices: Vec<Vec3> = (0..n)
            .map(|i| {
                let a = i as f32 / n as f32 * std::f32::consts::TAU;
                let r = if i % 2 == 0 { 2.0 } else { 0.7 };
                Vec3::new(r * a.cos(), r * a.sin(), 0.5)
            })
            .collect();
        let p = Polygon::new(vertices.clone()).unwrap();
        let fan: Vec<_> = (0..n)
            .map(|i| {
                crate::shape::Triangle::new(
                    Vec3::new(0.0, 0.0, 0.5),
                    vertices[i],
                    vertices[(i + 1) % n],
                )
                .unwrap()
            })
            .collect();
        for _ in 0..5000 {
            let q = random_in_box(
                &mut rng,
                Vec3::new(-2.0, -2.0, 0.0),
                Vec3::new(2.0, 2.0, 0.0),
            );
            let ray = down(q.x, q.y);
            let expected = fan.iter().any(|t| t.intersect(&ray).is_some());
            // Skip points within rounding distance of an edge.
            let on_edge = (0..n).any(|i| {
                let a = vertices[i].truncate();
                let b = vertices[(i + 1) % n].truncate();
                let e = b - a;
                let h = ((q.truncate() - a).dot(e) / e.length_squared()).clamp(0.0, 1.0);
                (a + e * h - q.truncate()).length() < 1e-4
            });
            if !on_edge {
                assert_eq!(p.intersect(&ray).is_some(), expected, "at {q}");
            }
        }
    }
}
