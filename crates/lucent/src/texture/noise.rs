//! Ken Perlin's improved gradient noise (SIGGRAPH 2002) in three dimensions, with its fractal sums.
//!
//! The value at p is a blend of the eight lattice corners c of p's unit cell: each corner has a
//! pseudo-random gradient g_c (one of the 12 edge directions of a cube, (±1, ±1, 0) and its axis
//! permutations, picked by hashing c through Perlin's permutation table) and contributes the
//! linear function g_c · (p - c). The contributions are interpolated with the quintic fade
//! s(t) = 6t^5 - 15t^4 + 10t^3, so the noise is C^2 and vanishes at every lattice point. The code
//! follows Perlin's reference implementation exactly (same table, same gradients, same order of
//! operations): `noise3_f64([3.14, 42.0, 7.0])` is the reference's 0.13691995878400012.
//!
//! Bounds used by interval arithmetic (the expressions' enclosures and the isosurface):
//! - |noise| <= [`NOISE_BOUND`] = 1.0364, not 1: in a cell the noise is Σ_c w_c(p) g_c · (p - c)
//!   with blend weights w_c >= 0 summing to 1, and the largest g · d over the gradient set is the
//!   sum of the two largest |d| components, so the worst case over every possible permutation
//!   table is max_p Σ_c w_c top2(|p - c|). Maximised numerically (a 201^3 grid refined locally)
//!   it is 1.036354, at (0.355, 0.481, 0.5) and its symmetric images. Perlin's own table attains
//!   it (some cells have the worst gradients), so the noise really leaves [-1, 1], by 3.6%.
//! - each partial derivative satisfies |∂noise/∂x_i| <= [`NOISE_LIPSCHITZ`] = 3.76: the same
//!   per-corner worst case of |∂w_c/∂x g_c · d + w_c g_c.x| peaks at 3.75 at the cell centre.
//! - each second partial derivative satisfies |∂²noise/∂x_i∂x_j| <= [`NOISE_CURVATURE`] = 12.1
//!   (the same worst case peaks at 12.035, for ∂²/∂x² at (0.261, 0.5, 0.455)).
//!
//! Hence over a box with centre m and half-widths h, each partial derivative lies within
//! ∂_i noise(m) ± K (h_x + h_y + h_z) (the noise is C^2), and noise ∈ noise(m) ± Σ_i G_i h_i with
//! G_i the largest |∂_i noise| so bounded, never more than L (h_x + h_y + h_z), clamped to ±B:
//! [`noise3_interval`], [`noise3_enclosure_f64`]. Both widths shrink with the box, the derivative
//! enclosure to the exact gradient, which lets the isosurface prove a piece of ray monotone.

use glam::Vec3;

/// Upper bound of |noise3| (see the module documentation): 1.036354 rounded up.
pub const NOISE_BOUND: f64 = 1.0364;

/// Upper bound of every partial derivative |∂noise3/∂x_i|: 3.75 with a margin.
pub const NOISE_LIPSCHITZ: f64 = 3.76;

/// Upper bound of every second partial derivative |∂²noise3/∂x_i∂x_j|: 12.035 with a margin.
pub const NOISE_CURVATURE: f64 = 12.1;

/// The most octaves `fbm` and `turbulence` sum; more add nothing visible in f32.
pub const MAX_OCTAVES: u32 = 24;

/// Ken Perlin's permutation of 0..=255, from the reference implementation.
const PERMUTATION: [u8; 256] = [
    151, 160, 137, 91, 90, 15, 131, 13, 201, 95, 96, 53, 194, 233, 7, 225, 140, 36, 103, 30, 69,
    142, 8, 99, 37, 240, 21, 10, 23, 190, 6, 148, 247, 120, 234, 75, 0, 26, 197, 62, 94, 252, 219,
    203, 117, 35, 11, 32, 57, 177, 33, 88, 237, 149, 56, 87, 174, 20, 125, 136, 171, 168, 68, 175,
    74, 165, 71, 134, 139, 48, 27, 166, 77, 146, 158, 231, 83, 111, 229, 122, 60, 211, 133, 230,
    220, 105, 92, 41, 55, 46, 245, 40, 244, 102, 143, 54, 65, 25, 63, 161, 1, 216, 80, 73, 209, 76,
    132, 187, 208, 89, 18, 169, 200, 196, 135, 130, 116, 188, 159, 86, 164, 100, 109, 198, 173,
    186, 3, 64, 52, 217, 226, 250, 124, 123, 5, 202, 38, 147, 118, 126, 255, 82, 85, 212, 207, 206,
    59, 227, 47, 16, 58, 17, 182, 189, 28, 42, 223, 183, 170, 213, 119, 248, 152, 2, 44, 154, 163,
    70, 221, 153, 101, 155, 167, 43, 172, 9, 129, 22, 39, 253, 19, 98, 108, 110, 79, 113, 224, 232,
    178, 185, 112, 104, 218, 246, 97, 228, 251, 34, 242, 193, 238, 210, 144, 12, 191, 179, 162,
    241, 81, 51, 145, 235, 249, 14, 239, 107, 49, 192, 214, 31, 181, 199, 106, 157, 184, 84, 204,
    176, 115, 121, 50, 45, 127, 4, 150, 254, 138, 236, 205, 93, 222, 114, 67, 29, 24, 72, 243, 141,
    128, 195, 78, 66, 215, 61, 156, 180,
];

/// The permutation twice over, so that `hash[a + 1]` etc. never wrap (as in the reference).
const HASH: [u8; 512] = {
    let mut table = [0u8; 512];
    let mut i = 0;
    while i < 512 {
        table[i] = PERMUTATION[i & 255];
        i += 1;
    }
    table
};

/// Perlin's fade curve 6t^5 - 15t^4 + 10t^3: zero first and second derivatives at 0 and 1.
#[inline(always)]
fn fade(t: f64) -> f64 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

/// d fade / dt = 30 t^2 (1 - t)^2.
#[inline(always)]
fn fade_derivative(t: f64) -> f64 {
    let s = t * (1.0 - t);
    30.0 * s * s
}

#[inline(always)]
fn lerp(t: f64, a: f64, b: f64) -> f64 {
    a + t * (b - a)
}

/// The gradient picked by the low four bits of a hash, as in the reference's `grad`: the 12 cube
/// edge directions, four of them twice so that 16 cases are a cheap mask.
#[inline(always)]
fn gradient_vector(hash: u8) -> [f64; 3] {
    let h = hash & 15;
    let u_sign = if h & 1 == 0 { 1.0 } else { -1.0 };
    let v_sign = if h & 2 == 0 { 1.0 } else { -1.0 };
    let mut g = [0.0; 3];
    // u is x for h < 8, else y; v is y for h < 4, x for 12 and 14, else z.
    let u_axis = if h < 8 { 0 } else { 1 };
    let v_axis = if h < 4 {
        1
    } else if h == 12 || h == 14 {
        0
    } else {
        2
    };
    g[u_axis] = u_sign;
    g[v_axis] = v_sign;
    g
}

/// The reference's `grad(hash, x, y, z)`: g · (x, y, z) with the same operation order.
#[inline(always)]
fn grad(hash: u8, x: f64, y: f64, z: f64) -> f64 {
    let h = hash & 15;
    let u = if h < 8 { x } else { y };
    let v = if h < 4 {
        y
    } else if h == 12 || h == 14 {
        x
    } else {
        z
    };
    (if h & 1 == 0 { u } else { -u }) + (if h & 2 == 0 { v } else { -v })
}

/// A coordinate split into its lattice cell (mod 256) and the offset inside the cell in [0, 1).
#[inline(always)]
fn split(x: f64) -> (usize, f64) {
    let floor = x.floor();
    // `as i64` saturates (and maps NaN to 0), so any input is a valid index; the offset of a
    // non-finite input stays NaN and so does the noise.
    ((floor as i64 & 255) as usize, x - floor)
}

/// The hashes of the eight corners of a cell, indexed by (dx | dy << 1 | dz << 2).
#[inline(always)]
fn corner_hashes(xi: usize, yi: usize, zi: usize) -> [u8; 8] {
    let a = HASH[xi] as usize + yi;
    let aa = HASH[a] as usize + zi;
    let ab = HASH[a + 1] as usize + zi;
    let b = HASH[xi + 1] as usize + yi;
    let ba = HASH[b] as usize + zi;
    let bb = HASH[b + 1] as usize + zi;
    [
        HASH[aa],
        HASH[ba],
        HASH[ab],
        HASH[bb],
        HASH[aa + 1],
        HASH[ba + 1],
        HASH[ab + 1],
        HASH[bb + 1],
    ]
}

/// Improved noise at p in f64, bit for bit the reference implementation. Within ±[`NOISE_BOUND`],
/// 0 at every lattice point.
pub fn noise3_f64(p: [f64; 3]) -> f64 {
    let (xi, x) = split(p[0]);
    let (yi, y) = split(p[1]);
    let (zi, z) = split(p[2]);
    let (u, v, w) = (fade(x), fade(y), fade(z));
    let h = corner_hashes(xi, yi, zi);
    lerp(
        w,
        lerp(
            v,
            lerp(u, grad(h[0], x, y, z), grad(h[1], x - 1.0, y, z)),
            lerp(
                u,
                grad(h[2], x, y - 1.0, z),
                grad(h[3], x - 1.0, y - 1.0, z),
            ),
        ),
        lerp(
            v,
            lerp(
                u,
                grad(h[4], x, y, z - 1.0),
                grad(h[5], x - 1.0, y, z - 1.0),
            ),
            lerp(
                u,
                grad(h[6], x, y - 1.0, z - 1.0),
                grad(h[7], x - 1.0, y - 1.0, z - 1.0),
            ),
        ),
    )
}

/// Noise and its exact gradient at p (the derivative of the same trilinear blend of fades).
pub fn noise3_with_gradient(p: [f64; 3]) -> (f64, [f64; 3]) {
    let (xi, x) = split(p[0]);
    let (yi, y) = split(p[1]);
    let (zi, z) = split(p[2]);
    let offset = [x, y, z];
    let fades = [fade(x), fade(y), fade(z)];
    let slopes = [fade_derivative(x), fade_derivative(y), fade_derivative(z)];
    let h = corner_hashes(xi, yi, zi);
    let mut gradient = [0.0; 3];
    for (corner, &hash) in h.iter().enumerate() {
        let bits = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
        let g = gradient_vector(hash);
        let mut weight = [0.0; 3];
        let mut weight_slope = [0.0; 3];
        let mut linear = 0.0;
        for axis in 0..3 {
            let (w, dw) = if bits[axis] == 1 {
                (fades[axis], slopes[axis])
            } else {
                (1.0 - fades[axis], -slopes[axis])
            };
            weight[axis] = w;
            weight_slope[axis] = dw;
            linear += g[axis] * (offset[axis] - bits[axis] as f64);
        }
        let blend = weight[0] * weight[1] * weight[2];
        gradient[0] += weight_slope[0] * weight[1] * weight[2] * linear + blend * g[0];
        gradient[1] += weight[0] * weight_slope[1] * weight[2] * linear + blend * g[1];
        gradient[2] += weight[0] * weight[1] * weight_slope[2] * linear + blend * g[2];
    }
    (noise3_f64(p), gradient)
}

/// Improved noise at p, in [-NOISE_BOUND, NOISE_BOUND] ⊂ [-1.0364, 1.0364]; deterministic (no
/// seed: the permutation is Perlin's), 0 at integer lattice points, C^2.
pub fn noise3(p: Vec3) -> f32 {
    noise3_f64([p.x as f64, p.y as f64, p.z as f64]) as f32
}

/// Conservative enclosures over the box [lo, hi] (corners in any order), in f64, of the noise
/// and of its three partial derivatives: (value, [∂x, ∂y, ∂z]), each as (low, high). Tight (width
/// O(box size)) for small boxes; ±B and ±L for large or non-finite ones.
pub fn noise3_enclosure_f64(lo: [f64; 3], hi: [f64; 3]) -> ((f64, f64), [(f64, f64); 3]) {
    let mut center = [0.0; 3];
    let mut half = [0.0; 3];
    for axis in 0..3 {
        let (a, b) = if lo[axis] <= hi[axis] {
            (lo[axis], hi[axis])
        } else {
            (hi[axis], lo[axis])
        };
        center[axis] = 0.5 * a + 0.5 * b;
        // Half-width measured to both ends, so the rounding of the centre is covered.
        half[axis] = (center[axis] - a).max(b - center[axis]);
    }
    let spread: f64 = half.iter().sum();
    let whole = (
        (-NOISE_BOUND, NOISE_BOUND),
        [(-NOISE_LIPSCHITZ, NOISE_LIPSCHITZ); 3],
    );
    if !(spread.is_finite() && center.iter().all(|c| c.is_finite())) {
        return whole;
    }
    let (value, gradient) = noise3_with_gradient(center);
    // Relative margins cover rounding in the evaluation (a few ulps of values of order 1).
    const MARGIN: f64 = 1e-12;
    let curvature_reach = NOISE_CURVATURE * spread * (1.0 + MARGIN) + 1e-14;
    let mut partials = [(0.0, 0.0); 3];
    let mut value_reach = 0.0;
    for axis in 0..3 {
        let low = (gradient[axis] - curvature_reach).max(-NOISE_LIPSCHITZ);
        let high = (gradient[axis] + curvature_reach).min(NOISE_LIPSCHITZ);
        partials[axis] = (low, high);
        value_reach += low.abs().max(high.abs()) * half[axis];
    }
    let value_reach = value_reach.min(NOISE_LIPSCHITZ * spread) * (1.0 + MARGIN) + 1e-14;
    (
        (
            (value - value_reach).max(-NOISE_BOUND),
            (value + value_reach).min(NOISE_BOUND),
        ),
        partials,
    )
}

/// A conservative enclosure of noise over the box [lo, hi] (corners in any order) in f64 (the
/// value part of [`noise3_enclosure_f64`]).
pub fn noise3_interval_f64(lo: [f64; 3], hi: [f64; 3]) -> (f64, f64) {
    noise3_enclosure_f64(lo, hi).0
}

/// A conservative enclosure (low, high) of `noise3` over the box [min, max].
pub fn noise3_interval(min: Vec3, max: Vec3) -> (f32, f32) {
    let (lo, hi) = noise3_interval_f64(
        [min.x as f64, min.y as f64, min.z as f64],
        [max.x as f64, max.y as f64, max.z as f64],
    );
    // Round outward: the f32 results of `noise3` inside the box round from values in [lo, hi].
    let down = lo as f32;
    let up = hi as f32;
    (
        if down as f64 > lo {
            down.next_down()
        } else {
            down
        },
        if (up as f64) < hi { up.next_up() } else { up },
    )
}

/// Fractional Brownian motion: Σ_{k < octaves} gain^k noise(lacunarity^k p). Not normalised:
/// |fbm| <= NOISE_BOUND Σ |gain|^k. `octaves` is capped at [`MAX_OCTAVES`].
pub fn fbm(p: Vec3, octaves: u32, lacunarity: f32, gain: f32) -> f32 {
    fractal_sum(p, octaves, lacunarity, gain, |n| n)
}

/// Perlin's turbulence: Σ_{k < octaves} gain^k |noise(lacunarity^k p)|, in [0, NOISE_BOUND Σ
/// |gain|^k]; the creases where the noise changes sign make marble veins and flames.
pub fn turbulence(p: Vec3, octaves: u32, lacunarity: f32, gain: f32) -> f32 {
    fractal_sum(p, octaves, lacunarity, gain, f64::abs)
}

fn fractal_sum(
    p: Vec3,
    octaves: u32,
    lacunarity: f32,
    gain: f32,
    shape: impl Fn(f64) -> f64,
) -> f32 {
    let point = [p.x as f64, p.y as f64, p.z as f64];
    let (lacunarity, gain) = (lacunarity as f64, gain as f64);
    let mut frequency = 1.0;
    let mut amplitude = 1.0;
    let mut sum = 0.0;
    for _ in 0..octaves.min(MAX_OCTAVES) {
        let scaled = [
            point[0] * frequency,
            point[1] * frequency,
            point[2] * frequency,
        ];
        sum += amplitude * shape(noise3_f64(scaled));
        frequency *= lacunarity;
        amplitude *= gain;
    }
    sum as f32
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    fn random_point(rng: &mut Rng, extent: f32) -> [f64; 3] {
        let p = rng.in_box(Vec3::splat(-extent), Vec3::splat(extent));
        [p.x as f64, p.y as f64, p.z as f64]
    }

    #[test]
    // 3.14 is the reference's own input, not an approximation of π.
    #[allow(clippy::approx_constant)]
    fn matches_perlins_reference_value() {
        // The value printed by Perlin's ImprovedNoise.java for noise(3.14, 42, 7).
        let value = noise3_f64([3.14, 42.0, 7.0]);
        assert!((value - 0.13691995878400012).abs() < 1e-15, "{value}");
        // Same point in f32 form.
        assert!((noise3(Vec3::new(3.14, 42.0, 7.0)) - 0.136_919_96).abs() < 1e-5);
    }

    #[test]
    fn zero_at_lattice_points_and_deterministic() {
        for x in -3..=3 {
            for y in -3..=3 {
                for z in [-300, -1, 0, 2, 255, 256, 1000] {
                    let p = [x as f64, y as f64, z as f64];
                    assert_eq!(noise3_f64(p), 0.0, "{p:?}");
                }
            }
        }
        let mut rng = Rng::new(3, 0);
        for _ in 0..100 {
            let p = random_point(&mut rng, 50.0);
            assert_eq!(noise3_f64(p).to_bits(), noise3_f64(p).to_bits());
        }
        // Not trivially zero away from the lattice.
        assert!(noise3_f64([0.5, 0.25, 0.75]).abs() > 1e-3);
    }

    #[test]
    fn values_stay_within_the_bound_and_use_the_range() {
        let mut rng = Rng::new(11, 0);
        let (mut low, mut high) = (0.0f64, 0.0f64);
        for _ in 0..200_000 {
            let n = noise3_f64(random_point(&mut rng, 64.0));
            low = low.min(n);
            high = high.max(n);
        }
        assert!(high <= NOISE_BOUND && low >= -NOISE_BOUND, "{low} {high}");
        // The range is really used (about ±0.95 is reached by random sampling).
        assert!(high > 0.8 && low < -0.8, "{low} {high}");
    }

    #[test]
    fn bound_holds_for_every_possible_gradient_choice() {
        // Worst case over all permutation tables: Σ_c w_c top2(|p - c|) (module documentation),
        // on a grid of the unit cell.
        let n = 60;
        let mut worst = 0.0f64;
        for i in 0..=n {
            for j in 0..=n {
                for k in 0..=n {
                    let p = [
                        i as f64 / n as f64,
                        j as f64 / n as f64,
                        k as f64 / n as f64,
                    ];
                    let mut sum = 0.0;
                    for corner in 0..8 {
                        let mut weight = 1.0;
                        let mut d = [0.0f64; 3];
                        for axis in 0..3 {
                            let bit = (corner >> axis) & 1;
                            let f = fade(p[axis]);
                            weight *= if bit == 1 { f } else { 1.0 - f };
                            d[axis] = (p[axis] - bit as f64).abs();
                        }
                        d.sort_by(f64::total_cmp);
                        sum += weight * (d[1] + d[2]);
                    }
                    worst = worst.max(sum);
                }
            }
        }
        assert!(worst <= NOISE_BOUND, "{worst}");
        assert!(worst > 1.03, "the bound is tight: {worst}");
    }

    #[test]
    fn curvature_bound_holds_for_every_possible_gradient_choice() {
        // Worst case over all permutation tables of |∂²/∂x²| and |∂²/∂x∂y| (the other pairs are
        // the same by symmetry): Σ_c max_g |∂_ij (w_c g · (p - c))|, on a grid of the cell.
        let n = 40;
        let gradients: Vec<[f64; 3]> = (0..12u8).map(gradient_vector).collect();
        let mut worst = 0.0f64;
        for i in 0..=n {
            for j in 0..=n {
                for k in 0..=n {
                    let p = [
                        i as f64 / n as f64,
                        j as f64 / n as f64,
                        k as f64 / n as f64,
                    ];
                    let (mut xx, mut xy) = (0.0, 0.0);
                    for corner in 0..8 {
                        let bit = |axis: usize| (corner >> axis) & 1;
                        let sign = |axis: usize| if bit(axis) == 1 { 1.0 } else { -1.0 };
                        let w = |axis: usize| {
                            let f = fade(p[axis]);
                            if bit(axis) == 1 {
                                f
                            } else {
                                1.0 - f
                            }
                        };
                        let dw = |axis: usize| sign(axis) * fade_derivative(p[axis]);
                        let t = p[0];
                        let ddw = sign(0) * (60.0 * t - 180.0 * t * t + 120.0 * t * t * t);
                        let (mut best_xx, mut best_xy) = (0.0f64, 0.0f64);
                        for g in &gradients {
                            let linear: f64 = (0..3).map(|a| g[a] * (p[a] - bit(a) as f64)).sum();
                            let second =
                                ddw * w(1) * w(2) * linear + 2.0 * dw(0) * w(1) * w(2) * g[0];
                            let mixed = dw(0) * dw(1) * w(2) * linear
                                + dw(0) * w(1) * w(2) * g[1]
                                + w(0) * dw(1) * w(2) * g[0];
                            best_xx = best_xx.max(second.abs());
                            best_xy = best_xy.max(mixed.abs());
                        }
                        xx += best_xx;
                        xy += best_xy;
                    }
                    worst = worst.max(xx).max(xy);
                }
            }
        }
        assert!(worst <= NOISE_CURVATURE, "{worst}");
        assert!(worst > 11.5, "the bound is tight: {worst}");
    }

    #[test]
    fn continuous_and_gradient_matches_differences() {
        let mut rng = Rng::new(5, 0);
        for _ in 0..2000 {
            let p = random_point(&mut rng, 20.0);
            let (value, gradient) = noise3_with_gradient(p);
            assert_eq!(value, noise3_f64(p));
            let h = 1e-6;
            for axis in 0..3 {
                assert!(gradient[axis].abs() <= NOISE_LIPSCHITZ, "{gradient:?}");
                let mut a = p;
                let mut b = p;
                a[axis] -= h;
                b[axis] += h;
                let (fa, fb) = (noise3_f64(a), noise3_f64(b));
                // Continuity: a tiny step changes the value by at most L times the step.
                assert!((fb - fa).abs() <= NOISE_LIPSCHITZ * 2.0 * h * 1.001);
                let difference = (fb - fa) / (2.0 * h);
                assert!(
                    (difference - gradient[axis]).abs() < 1e-5,
                    "{p:?} axis {axis}: {difference} vs {}",
                    gradient[axis]
                );
            }
        }
        // Across a cell face the value is continuous too (C^2 fade).
        let below = noise3_f64([2.0 - 1e-12, 0.3, 0.6]);
        let above = noise3_f64([2.0 + 1e-12, 0.3, 0.6]);
        assert!((below - above).abs() < 1e-10);
    }

    #[test]
    fn interval_contains_sampled_values() {
        let mut rng = Rng::new(9, 0);
        for round in 0..3000 {
            let center = random_point(&mut rng, 30.0);
            // Box sizes from 1e-4 to 10 cells.
            let size = 10f64.powf(-4.0 + 5.0 * rng.next_f32() as f64);
            let lo = center;
            let hi = [
                center[0] + size,
                center[1] + size * 0.5,
                center[2] + size * 0.25,
            ];
            let (low, high) = noise3_interval_f64(lo, hi);
            assert!(low <= high);
            for _ in 0..20 {
                let s = [
                    rng.next_f32() as f64,
                    rng.next_f32() as f64,
                    rng.next_f32() as f64,
                ];
                let q = [
                    lo[0] + (hi[0] - lo[0]) * s[0],
                    lo[1] + (hi[1] - lo[1]) * s[1],
                    lo[2] + (hi[2] - lo[2]) * s[2],
                ];
                let n = noise3_f64(q);
                assert!(
                    low <= n && n <= high,
                    "round {round}: {n} not in [{low}, {high}]"
                );
            }
            if size < 1e-3 {
                // Small boxes give tight enclosures.
                assert!(high - low <= 2.0 * NOISE_LIPSCHITZ * 1.75 * size * 1.01 + 1e-13);
            }
            let (_, partials) = noise3_enclosure_f64(lo, hi);
            for _ in 0..10 {
                let s = [
                    rng.next_f32() as f64,
                    rng.next_f32() as f64,
                    rng.next_f32() as f64,
                ];
                let q = [
                    lo[0] + (hi[0] - lo[0]) * s[0],
                    lo[1] + (hi[1] - lo[1]) * s[1],
                    lo[2] + (hi[2] - lo[2]) * s[2],
                ];
                let (_, gradient) = noise3_with_gradient(q);
                for axis in 0..3 {
                    let (low, high) = partials[axis];
                    assert!(
                        low <= gradient[axis] && gradient[axis] <= high,
                        "round {round}: ∂{axis} = {} not in [{low}, {high}]",
                        gradient[axis]
                    );
                    if size < 1e-3 {
                        assert!(high - low <= 2.0 * NOISE_CURVATURE * 1.75 * size * 1.01 + 1e-13);
                    }
                }
            }
        }
        let (low, high) = noise3_interval(Vec3::splat(-100.0), Vec3::splat(100.0));
        assert!(low <= -1.0 && high >= 1.0);
        let (low, high) = noise3_interval(Vec3::new(0.5, 0.25, 0.75), Vec3::new(0.5, 0.25, 0.75));
        let n = noise3(Vec3::new(0.5, 0.25, 0.75));
        assert!(low <= n && n <= high && high - low < 1e-6);
    }

    #[test]
    fn fractal_sums() {
        let p = Vec3::new(0.3, 1.7, -2.2);
        assert_eq!(fbm(p, 1, 2.0, 0.5), noise3(p));
        let expected = noise3_f64([0.3f32 as f64, 1.7f32 as f64, -2.2f32 as f64])
            + 0.5 * noise3_f64([0.6f32 as f64, 3.4f32 as f64, -4.4f32 as f64]);
        assert!((fbm(p, 2, 2.0, 0.5) as f64 - expected).abs() < 1e-6);
        assert_eq!(fbm(p, 0, 2.0, 0.5), 0.0);
        let mut rng = Rng::new(1, 0);
        for _ in 0..1000 {
            let q = rng.in_box(Vec3::splat(-10.0), Vec3::splat(10.0));
            let t = turbulence(q, 6, 2.0, 0.5);
            let bound = NOISE_BOUND as f32 * 2.0;
            assert!((0.0..=bound).contains(&t), "{t}");
            assert!(fbm(q, 6, 2.0, 0.5).abs() <= bound);
            assert!(t >= fbm(q, 6, 2.0, 0.5).abs() - 1e-6, "triangle inequality");
        }
        // A huge octave count is capped rather than looping for ever.
        assert!(fbm(p, u32::MAX, 2.0, 0.5).is_finite());
    }
}
