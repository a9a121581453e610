//! One triangle against the eight rays of a packet at once (the eye rays of a 4 x 2 block of
//! pixels), a ray per AVX lane. It is the watertight test of [`Triangle::intersect_sheared`]
//! with that test's operations in their order (no fused multiply-add), so a lane it decides has
//! exactly the hit its ray has alone, bit for bit; the lanes sharing one axis permutation of the
//! shear (nearly always all of a block: the permutation changes only where the direction's
//! largest component does) are tested together.

use super::triangle::{RayShear, Triangle};
use super::triangle_block::TriangleHits;
use crate::geometry::Ray;

/// Eight rays' parts of the test, lane by lane: origin, shear and range start, for rays whose
/// shears share the axis permutation `(kx, ky, kz)`.
#[derive(Clone, Copy, Debug)]
pub struct ShearedRays8 {
    kx: usize,
    ky: usize,
    kz: usize,
    origin: [[f32; 8]; 3],
    shear_x: [f32; 8],
    shear_y: [f32; 8],
    scale_z: [f32; 8],
    t_min: [f32; 8],
}

impl ShearedRays8 {
    /// The rays of `rays` with their shears `shears` (`RayShear::new` of each direction), and
    /// the mask of lanes among `lanes` whose permutation is that of the lowest lane of `lanes`
    /// (the ones [`Triangle::intersect_rays8`] may decide).
    pub fn new(rays: &[Ray; 8], shears: &[RayShear; 8], lanes: u32) -> (ShearedRays8, u32) {
        let lead = &shears[(lanes.trailing_zeros() & 7) as usize];
        let shared = (0..8)
            .filter(|&i| {
                let s = &shears[i];
                lanes & (1 << i) != 0 && (s.kx, s.ky, s.kz) == (lead.kx, lead.ky, lead.kz)
            })
            .fold(0u32, |mask, i| mask | 1 << i);
        let rays8 = ShearedRays8 {
            kx: lead.kx,
            ky: lead.ky,
            kz: lead.kz,
            origin: std::array::from_fn(|axis| std::array::from_fn(|i| rays[i].origin[axis])),
            shear_x: std::array::from_fn(|i| shears[i].shear_x),
            shear_y: std::array::from_fn(|i| shears[i].shear_y),
            scale_z: std::array::from_fn(|i| shears[i].scale_z),
            t_min: std::array::from_fn(|i| rays[i].t_min),
        };
        (rays8, shared)
    }
}

/// Eight rays' answers for one triangle ([`Triangle::intersect_rays8`]), lane k for ray k.
pub type Hits8 = TriangleHits<8>;

impl Triangle {
    /// [`Triangle::intersect_sheared`] for the eight rays of `rays` at once, with ranges
    /// (`t_min`, `t_max[lane]`). Only the lanes whose shear has `rays`' permutation mean
    /// anything (the mask [`ShearedRays8::new`] gives).
    ///
    /// # Safety
    /// The CPU must have AVX.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    #[inline]
    pub unsafe fn intersect_rays8(&self, rays: &ShearedRays8, t_max: &[f32; 8]) -> Hits8 {
        use std::arch::x86_64::*;
        let c = &self.columns;
        let load = |lanes: &[f32; 8]| _mm256_loadu_ps(lanes.as_ptr());
        // Coordinate `axis` of vertex j relative to each lane's origin: the single test's
        // `column(axis) - splat(origin[axis])`, lane j there, one vector here.
        let along = |axis: usize| {
            let origin = load(&rays.origin[axis]);
            [0, 1, 2].map(|j| _mm256_sub_ps(_mm256_set1_ps(c[3 * axis + j]), origin))
        };
        let z = along(rays.kz);
        let (sx, sy) = (load(&rays.shear_x), load(&rays.shear_y));
        let ax = along(rays.kx);
        let x = [0, 1, 2].map(|j| _mm256_sub_ps(ax[j], _mm256_mul_ps(sx, z[j])));
        let ay = along(rays.ky);
        let y = [0, 1, 2].map(|j| _mm256_sub_ps(ay[j], _mm256_mul_ps(sy, z[j])));
        let cross = |a: usize, b: usize| {
            _mm256_sub_ps(_mm256_mul_ps(x[a], y[b]), _mm256_mul_ps(y[a], x[b]))
        };
        // The single test's edge functions, lane i opposite vertex i there.
        let e = [cross(2, 1), cross(0, 2), cross(1, 0)];
        let zero = _mm256_setzero_ps();
        let gt = e.map(|e| _mm256_cmp_ps::<_CMP_GT_OQ>(e, zero));
        let lt = e.map(|e| _mm256_cmp_ps::<_CMP_LT_OQ>(e, zero));
        let all = |m: [__m256; 3]| _mm256_and_ps(_mm256_and_ps(m[0], m[1]), m[2]);
        let any = |m: [__m256; 3]| _mm256_or_ps(_mm256_or_ps(m[0], m[1]), m[2]);
        let inside = _mm256_movemask_ps(_mm256_or_ps(all(gt), all(lt))) as u32;
        let sure_miss = _mm256_movemask_ps(_mm256_and_ps(any(gt), any(lt))) as u32;
        let determinant = _mm256_add_ps(_mm256_add_ps(e[0], e[1]), e[2]);
        let inverse = _mm256_div_ps(_mm256_set1_ps(1.0), determinant);
        let depths = _mm256_add_ps(
            _mm256_add_ps(_mm256_mul_ps(e[0], z[0]), _mm256_mul_ps(e[1], z[1])),
            _mm256_mul_ps(e[2], z[2]),
        );
        let t = _mm256_mul_ps(_mm256_mul_ps(load(&rays.scale_z), depths), inverse);
        let in_range = _mm256_and_ps(
            _mm256_cmp_ps::<_CMP_NEQ_OQ>(determinant, zero),
            _mm256_and_ps(
                _mm256_cmp_ps::<_CMP_GT_OQ>(t, load(&rays.t_min)),
                _mm256_cmp_ps::<_CMP_LT_OQ>(t, load(t_max)),
            ),
        );
        let mut hits = Hits8 {
            t: [0.0; 8],
            u: [0.0; 8],
            v: [0.0; 8],
            hits: inside & _mm256_movemask_ps(in_range) as u32,
            undecided: !(inside | sure_miss) & 0xff,
        };
        _mm256_storeu_ps(hits.t.as_mut_ptr(), t);
        _mm256_storeu_ps(hits.u.as_mut_ptr(), _mm256_mul_ps(e[1], inverse));
        _mm256_storeu_ps(hits.v.as_mut_ptr(), _mm256_mul_ps(e[2], inverse));
        hits
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use glam::Vec3;

    /// Every decided lane is the single test's answer, bit for bit, and every lane the single
    /// test hits is decided as a hit or left undecided: rays from one eye (as a packet's) and
    /// from eight origins, aimed at random points, vertices and edges of random triangles, with
    /// ranges that cut some hits off.
    #[test]
    fn each_lane_is_its_rays_own_test() {
        if !std::arch::is_x86_feature_detected!("avx") {
            eprintln!("no AVX: the eight-ray test never runs");
            return;
        }
        let mut rng = Rng::new(41, 8);
        let (mut hits, mut undecided, mut shared_lanes) = (0, 0, 0);
        for k in 0..4000 {
            let corner = |rng: &mut Rng| rng.in_box(Vec3::splat(-1.0), Vec3::splat(1.0));
            let (a, b, c) = (corner(&mut rng), corner(&mut rng), corner(&mut rng));
            let Some(triangle) = Triangle::new(a, b, c) else {
                continue;
            };
            let eye = rng.in_box(Vec3::splat(-4.0), Vec3::splat(4.0));
            let rays: [Ray; 8] = std::array::from_fn(|lane| {
                let origin = if k % 2 == 0 {
                    eye
                } else {
                    eye + corner(&mut rng) * 0.1
                };
                let (s, t) = (rng.next_f32(), rng.next_f32());
                let target = match lane % 4 {
                    0 => a,
                    1 => a + (b - a) * s,
                    _ => a + (b - a) * s + (c - a) * t * (1.0 - s),
                };
                let range = if lane % 3 == 0 { 2.0 } else { f32::INFINITY };
                if k % 5 == 0 {
                    // Straight down onto vertices and edges: projected coordinates exactly 0.
                    return Ray::with_range(target + Vec3::Z * 3.0, -Vec3::Z, 1e-4, range);
                }
                let direction = (target - origin).normalize_or(Vec3::Z);
                Ray::with_range(origin, direction, 1e-4, range)
            });
            let shears = rays.map(|r| RayShear::new(r.direction));
            let (rays8, shared) = ShearedRays8::new(&rays, &shears, 0xff);
            let t_max = rays.map(|r| r.t_max);
            // SAFETY: AVX was detected above.
            let found = unsafe { triangle.intersect_rays8(&rays8, &t_max) };
            assert_eq!(shared & 1, 1, "the lead lane shares its own permutation");
            shared_lanes += shared.count_ones();
            for lane in 0..8 {
                if shared & (1 << lane) == 0 {
                    continue;
                }
                let alone = triangle.intersect_sheared(&rays[lane], &shears[lane]);
                if found.undecided & (1 << lane) != 0 {
                    undecided += 1;
                    assert_eq!(found.hits & (1 << lane), 0, "ray {k} lane {lane}");
                    continue;
                }
                let got = (found.hits & (1 << lane) != 0).then(|| {
                    (
                        found.t[lane].to_bits(),
                        found.u[lane].to_bits(),
                        found.v[lane].to_bits(),
                    )
                });
                let want = alone.map(|h| (h.t.to_bits(), h.u.to_bits(), h.v.to_bits()));
                assert_eq!(got, want, "ray {k} lane {lane}");
                hits += got.is_some() as usize;
            }
        }
        assert!(hits > 5000, "{hits} hits");
        assert!(
            undecided > 100,
            "{undecided} undecided lanes (rays through vertices)"
        );
        assert!(
            shared_lanes > 20000,
            "{shared_lanes} lanes shared a permutation"
        );
    }
}
