# Ambient occlusion, the way VMD users light molecules in Tachyon: a sky light with 8 x 8
# cosine-weighted samples per shaded point darkens creases and contacts; a dim directional light
# adds shape. A helix of atoms with side groups stands on a floor.
camera: { position: [0, -9, 4.5], look_at: [0, 0, 1.6], up: [0, 0, 1], fov: 40 }
image: { width: 400, height: 400, max_depth: 3, background: [1, 1, 1] }
lights:
  - ambient_occlusion: { color: [0.85, 0.85, 0.85], samples: 8, max_distance: 3 }
  - directional: { direction: [0.4, 0.6, -1], color: [0.25, 0.25, 0.25], shadows: none }
materials:
  floor: { color: [0.9, 0.9, 0.9] }
  carbon: { color: [0.45, 0.75, 0.85], specular: 0.2, shininess: 30 }
  oxygen: { color: [0.9, 0.3, 0.25], specular: 0.2, shininess: 30 }
  nitrogen: { color: [0.35, 0.45, 0.95], specular: 0.2, shininess: 30 }
objects:
  - plane: { normal: [0, 0, 1] }
    material: floor
  - sphere: { center: [1.100, 0.000, 0.450], radius: 0.42 }
    material: carbon
  - sphere: { center: [1.813, 0.368, 0.550], radius: 0.33 }
    material: oxygen
  - sphere: { center: [0.895, 0.639, 0.570], radius: 0.42 }
    material: carbon
  - sphere: { center: [0.357, 1.040, 0.690], radius: 0.42 }
    material: carbon
  - sphere: { center: [-0.314, 1.054, 0.810], radius: 0.42 }
    material: carbon
  - sphere: { center: [-0.869, 1.633, 0.910], radius: 0.33 }
    material: nitrogen
  - sphere: { center: [-0.868, 0.676, 0.930], radius: 0.42 }
    material: carbon
  - sphere: { center: [-1.099, 0.046, 1.050], radius: 0.42 }
    material: carbon
  - sphere: { center: [-0.921, -0.601, 1.170], radius: 0.42 }
    material: carbon
  - sphere: { center: [-1.317, -1.299, 1.270], radius: 0.33 }
    material: oxygen
  - sphere: { center: [-0.400, -1.025, 1.290], radius: 0.42 }
    material: carbon
  - sphere: { center: [0.270, -1.066, 1.410], radius: 0.42 }
    material: carbon
  - sphere: { center: [0.839, -0.711, 1.530], radius: 0.42 }
    material: carbon
  - sphere: { center: [1.621, -0.892, 1.630], radius: 0.33 }
    material: nitrogen
  - sphere: { center: [1.096, -0.091, 1.650], radius: 0.42 }
    material: carbon
  - sphere: { center: [0.945, 0.563, 1.770], radius: 0.42 }
    material: carbon
  - sphere: { center: [0.442, 1.007, 1.890], radius: 0.42 }
    material: carbon
  - sphere: { center: [0.393, 1.808, 1.990], radius: 0.33 }
    material: oxygen
  - sphere: { center: [-0.225, 1.077, 2.010], radius: 0.42 }
    material: carbon
  - sphere: { center: [-0.809, 0.746, 2.130], radius: 0.42 }
    material: carbon
  - sphere: { center: [-1.091, 0.137, 2.250], radius: 0.42 }
    material: carbon
  - sphere: { center: [-1.845, -0.139, 2.350], radius: 0.33 }
    material: nitrogen
  - sphere: { center: [-0.968, -0.523, 2.370], radius: 0.42 }
    material: carbon
  - sphere: { center: [-0.484, -0.988, 2.490], radius: 0.42 }
    material: carbon
  - sphere: { center: [0.180, -1.085, 2.610], radius: 0.42 }
    material: carbon
  - sphere: { center: [0.659, -1.729, 2.710], radius: 0.33 }
    material: oxygen
  - sphere: { center: [0.777, -0.779, 2.730], radius: 0.42 }
    material: carbon
  - sphere: { center: [1.085, -0.182, 2.850], radius: 0.42 }
    material: carbon
  - sphere: { center: [0.989, 0.482, 2.970], radius: 0.42 }
    material: carbon
  - sphere: { center: [1.469, 1.125, 3.070], radius: 0.33 }
    material: nitrogen
  - sphere: { center: [0.525, 0.967, 3.090], radius: 0.42 }
    material: carbon
  - sphere: { center: [-0.135, 1.092, 3.210], radius: 0.42 }
    material: carbon
  - sphere: { center: [-0.744, 0.810, 3.330], radius: 0.42 }
    material: carbon
  - sphere: { center: [-1.497, 1.087, 3.430], radius: 0.33 }
    material: oxygen
  - sphere: { center: [-1.076, 0.227, 3.450], radius: 0.42 }
    material: carbon
  - sphere: { center: [-1.008, -0.441, 3.570], radius: 0.42 }
    material: carbon
  - sphere: { center: [-0.564, -0.944, 3.690], radius: 0.42 }
    material: carbon
  - sphere: { center: [-0.615, -1.745, 3.790], radius: 0.33 }
    material: nitrogen
