//! Four triangles against one ray at once, a triangle per SSE lane: the closest hit's test
//! ([`Triangle::intersect4`]) and the shadow rays' ([`Triangle::occluded4`]) of the leaves of
//! triangles only (`accel/leaves.rs`), from the four shapes or from their vertices kept by
//! coordinate ([`TriangleRows`], a small tree's; `_rows`). Each lane does the single
//! watertight test's operations in its order (no fused multiply-add), so a lane it decides has
//! exactly the single test's answer, bit for bit; a lane whose f32 edge functions cannot decide
//! is left to the single test and its exact fallback.

use super::triangle::{RayShear, Triangle};
use crate::geometry::Ray;
use glam::Vec4;

/// N lanes' answers of the triangle test: four triangles against one ray ([`Hits4`],
/// [`Triangle::intersect4`]) or one triangle against eight rays ([`super::Hits8`],
/// [`Triangle::intersect_rays8`]).
#[derive(Clone, Copy, Debug)]
pub struct TriangleHits<const N: usize> {
    /// Distances and barycentrics of the lanes in `hits`.
    pub t: [f32; N],
    pub u: [f32; N],
    pub v: [f32; N],
    /// Lanes hit within the range (bit k for lane k).
    pub hits: u32,
    /// Lanes the f32 edge functions cannot decide (one rounded to 0 or is NaN): their answer is
    /// [`Triangle::intersect_sheared`]'s, whose exact fallback decides them.
    pub undecided: u32,
}

/// Four triangles' tests against one ray, lane k for triangle k ([`Triangle::intersect4`]).
pub type Hits4 = TriangleHits<4>;

/// Four triangles' vertices by coordinate, `rows[axis][j]` holding coordinate `axis` of
/// vertex j of triangles 0 to 3 in its lanes: the form the four-at-a-time tests work in, kept
/// by a small tree's leaves so that a test need not gather it from the four shapes
/// ([`TriangleRows::of`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleRows {
    rows: [[Vec4; 3]; 3],
}

impl TriangleRows {
    /// The rows of four triangles (the same one may fill several lanes).
    pub fn of(triangles: [&Triangle; 4]) -> TriangleRows {
        TriangleRows {
            rows: [0, 1, 2].map(|axis| gathered(triangles, axis)),
        }
    }
}

/// Coordinate `axis` of vertex j of the four triangles, in the lanes of vector j.
#[inline(always)]
fn gathered(triangles: [&Triangle; 4], axis: usize) -> [Vec4; 3] {
    let m = glam::Mat4::from_cols(
        triangles[0].column(axis),
        triangles[1].column(axis),
        triangles[2].column(axis),
        triangles[3].column(axis),
    )
    .transpose();
    [m.x_axis, m.y_axis, m.z_axis]
}

impl Triangle {
    /// [`Triangle::intersect_sheared`] for four triangles at once, a triangle per SIMD lane:
    /// each lane does the single test's operations in its order (no fused multiply-add), so a
    /// decided lane has exactly the single test's hit, bit for bit. Lanes whose edge functions
    /// need the exact f64 signs are left `undecided`.
    #[inline(always)]
    pub fn intersect4(triangles: [&Triangle; 4], ray: &Ray, shear: &RayShear) -> Hits4 {
        Self::intersect4_edges(Edges4::new(triangles, ray, shear), ray, shear)
    }

    /// [`Triangle::intersect4`] of the four triangles whose rows these are.
    #[inline(always)]
    pub fn intersect4_rows(rows: &TriangleRows, ray: &Ray, shear: &RayShear) -> Hits4 {
        Self::intersect4_edges(Edges4::from_rows(rows, ray, shear), ray, shear)
    }

    #[inline(always)]
    fn intersect4_edges(edges: Edges4, ray: &Ray, shear: &RayShear) -> Hits4 {
        let (t, inverse) = edges.distances(shear);
        Hits4 {
            t: t.to_array(),
            u: (edges.e[1] * inverse).to_array(),
            v: (edges.e[2] * inverse).to_array(),
            hits: edges.inside & edges.in_range(t, ray),
            undecided: edges.undecided,
        }
    }

    /// [`Triangle::intersect_sheared`]`.is_some()` for four triangles at once, as
    /// [`Triangle::intersect4`] decides it (the lanes it hits, the lanes it leaves undecided),
    /// without the division where no lane's edge functions put the ray inside: a shadow ray
    /// misses most of the triangles it meets in a leaf.
    #[inline(always)]
    pub fn occluded4(triangles: [&Triangle; 4], ray: &Ray, shear: &RayShear) -> (u32, u32) {
        Self::occluded4_edges(Edges4::new(triangles, ray, shear), ray, shear)
    }

    /// [`Triangle::occluded4`] of the four triangles whose rows these are.
    #[inline(always)]
    pub fn occluded4_rows(rows: &TriangleRows, ray: &Ray, shear: &RayShear) -> (u32, u32) {
        Self::occluded4_edges(Edges4::from_rows(rows, ray, shear), ray, shear)
    }

    #[inline(always)]
    fn occluded4_edges(edges: Edges4, ray: &Ray, shear: &RayShear) -> (u32, u32) {
        if edges.inside == 0 {
            return (0, edges.undecided);
        }
        let (t, _) = edges.distances(shear);
        (edges.inside & edges.in_range(t, ray), edges.undecided)
    }
}

/// Four triangles' edge functions against one ray ([`Triangle::intersect4`]): lane k for
/// triangle k, the single test's operations in its order.
struct Edges4 {
    /// The edge functions, vector i opposite vertex i.
    e: [Vec4; 3],
    /// The vertices' depths along the sheared ray.
    z: [Vec4; 3],
    /// Lanes whose three edge functions share a nonzero sign.
    inside: u32,
    /// Lanes neither inside nor sure misses (an edge function rounded to 0 or NaN).
    undecided: u32,
}

impl Edges4 {
    #[inline(always)]
    fn new(triangles: [&Triangle; 4], ray: &Ray, shear: &RayShear) -> Edges4 {
        Self::from_axes(ray, shear, |axis| gathered(triangles, axis))
    }

    #[inline(always)]
    fn from_rows(rows: &TriangleRows, ray: &Ray, shear: &RayShear) -> Edges4 {
        Self::from_axes(ray, shear, |axis| rows.rows[axis.min(2)])
    }

    /// The edge functions from `rows(axis)`, coordinate `axis` of the three vertices of the
    /// four triangles.
    #[inline(always)]
    fn from_axes(ray: &Ray, shear: &RayShear, rows: impl Fn(usize) -> [Vec4; 3]) -> Edges4 {
        let o = ray.origin.to_array();
        // Coordinate `axis` of vertex j of the four triangles, relative to the origin.
        let along = |axis: usize| {
            let [v0, v1, v2] = rows(axis);
            let origin = Vec4::splat(o[axis.min(2)]);
            [v0 - origin, v1 - origin, v2 - origin]
        };
        let z = along(shear.kz);
        let (sx, sy) = (Vec4::splat(shear.shear_x), Vec4::splat(shear.shear_y));
        let ax = along(shear.kx);
        let x = [0, 1, 2].map(|j| ax[j] - sx * z[j]);
        let ay = along(shear.ky);
        let y = [0, 1, 2].map(|j| ay[j] - sy * z[j]);
        // The single test's edge functions (lane i opposite vertex i there, one per vector here).
        let e0 = x[2] * y[1] - y[2] * x[1];
        let e1 = x[0] * y[2] - y[0] * x[2];
        let e2 = x[1] * y[0] - y[1] * x[0];
        let zero = Vec4::ZERO;
        let positive = e0.cmpgt(zero) & e1.cmpgt(zero) & e2.cmpgt(zero);
        let negative = e0.cmplt(zero) & e1.cmplt(zero) & e2.cmplt(zero);
        let some_positive = e0.cmpgt(zero) | e1.cmpgt(zero) | e2.cmpgt(zero);
        let some_negative = e0.cmplt(zero) | e1.cmplt(zero) | e2.cmplt(zero);
        let inside = (positive | negative).bitmask();
        let sure_miss = (some_positive & some_negative).bitmask();
        Edges4 {
            e: [e0, e1, e2],
            z,
            inside,
            undecided: !(inside | sure_miss) & 0b1111,
        }
    }

    /// Each lane's hit distance and the inverse of its determinant.
    #[inline(always)]
    fn distances(&self, shear: &RayShear) -> (Vec4, Vec4) {
        let [e0, e1, e2] = self.e;
        let determinant = e0 + e1 + e2;
        let inverse = Vec4::ONE / determinant;
        let depth = e0 * self.z[0] + e1 * self.z[1] + e2 * self.z[2];
        let t = Vec4::splat(shear.scale_z) * depth * inverse;
        (t, inverse)
    }

    /// Lanes with a nonzero determinant and the distance inside the ray's open range.
    #[inline(always)]
    fn in_range(&self, t: Vec4, ray: &Ray) -> u32 {
        let [e0, e1, e2] = self.e;
        let determinant = e0 + e1 + e2;
        (determinant.cmpne(Vec4::ZERO)
            & t.cmpgt(Vec4::splat(ray.t_min))
            & t.cmplt(Vec4::splat(ray.t_max)))
        .bitmask()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::shape::LocalHit;
    use glam::Vec3;

    /// A small grid mesh (shared vertices, bitwise) with some huge and tiny triangles, and rays
    /// aimed at its vertices, edge midpoints and random points: four-at-a-time lanes that are
    /// decided have the single test's answer bit for bit, and only undecided lanes differ from
    /// a plain f32 decision.
    #[test]
    fn four_at_a_time_lanes_are_the_single_test_bit_for_bit() {
        let mut rng = Rng::new(27, 4);
        let mut triangles = Vec::new();
        for i in 0..4 {
            for j in 0..4 {
                let p = |a: usize, b: usize| {
                    Vec3::new(
                        a as f32 * 0.5,
                        b as f32 * 0.5,
                        ((a * 7 + b * 3) % 5) as f32 * 0.1,
                    )
                };
                triangles.extend(Triangle::new(p(i, j), p(i + 1, j), p(i + 1, j + 1)));
                triangles.extend(Triangle::new(p(i, j), p(i + 1, j + 1), p(i, j + 1)));
            }
        }
        for _ in 0..8 {
            let c = rng.in_box(Vec3::splat(-1.0), Vec3::splat(3.0));
            let scale = [1e-4f32, 1.0, 1e4][rng.next_u32() as usize % 3];
            triangles.extend(Triangle::new(
                c,
                c + rng.unit_vector() * scale,
                c + rng.unit_vector() * scale,
            ));
        }
        let (mut decided, mut undecided, mut hits) = (0, 0, 0);
        for k in 0..20_000 {
            let target = match k % 3 {
                0 => triangles[k % triangles.len()].vertex((k / 3) % 3),
                1 => {
                    let t = &triangles[k % triangles.len()];
                    (t.vertex(k % 3) + t.vertex((k + 1) % 3)) * 0.5
                }
                _ => rng.in_box(Vec3::splat(-0.5), Vec3::splat(2.5)),
            };
            let origin = match k % 4 {
                // Axis-aligned rays as well as general ones.
                0 => target + Vec3::Z * 3.0,
                1 => target - Vec3::X * 2.0,
                _ => rng.in_box(Vec3::splat(-4.0), Vec3::splat(6.0)),
            };
            let Some(direction) = (target - origin).try_normalize() else {
                continue;
            };
            let range = if k % 2 == 0 { f32::INFINITY } else { 3.0 };
            let ray = Ray::with_range(origin, direction, 0.0, range);
            let shear = RayShear::new(direction);
            let start = (k * 7) % (triangles.len() - 3);
            let four = [0, 1, 2, 3].map(|i| &triangles[start + i]);
            let block = Triangle::intersect4(four, &ray, &shear);
            // The shadow rays' test decides as the closest hit's, lane for lane.
            let (occluded, occluded_undecided) = Triangle::occluded4(four, &ray, &shear);
            assert_eq!(
                (occluded, occluded_undecided),
                (block.hits, block.undecided),
                "ray {k}"
            );
            // The rows a small tree keeps give the gathered block's answers, bit for bit.
            let rows = TriangleRows::of(four);
            let from_rows = Triangle::intersect4_rows(&rows, &ray, &shear);
            let lanes_bits = |h: &Hits4| {
                (
                    h.t.map(f32::to_bits),
                    h.u.map(f32::to_bits),
                    h.v.map(f32::to_bits),
                    h.hits,
                    h.undecided,
                )
            };
            assert_eq!(lanes_bits(&from_rows), lanes_bits(&block), "ray {k}");
            assert_eq!(
                Triangle::occluded4_rows(&rows, &ray, &shear),
                (occluded, occluded_undecided),
                "ray {k}"
            );
            for (lane, triangle) in four.iter().enumerate() {
                let single = triangle.intersect_sheared(&ray, &shear);
                if block.undecided & (1 << lane) != 0 {
                    undecided += 1;
                    assert_eq!(block.hits & (1 << lane), 0, "an undecided lane is no hit");
                    continue;
                }
                decided += 1;
                let lane_hit = (block.hits & (1 << lane) != 0)
                    .then(|| LocalHit::new(block.t[lane], block.u[lane], block.v[lane]));
                let bits =
                    |h: Option<LocalHit>| h.map(|h| (h.t.to_bits(), h.u.to_bits(), h.v.to_bits()));
                assert_eq!(bits(lane_hit), bits(single), "ray {k}, lane {lane}");
                hits += single.is_some() as usize;
            }
        }
        assert!(
            hits > 500 && undecided > 100 && decided > 50_000,
            "{hits} {undecided} {decided}"
        );
    }
}
