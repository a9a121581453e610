# Every light kind, each alone in its own cell of a shelf (the walls' shadows keep them apart).
# Bottom row, left to right: point (no falloff), point with inverse_square falloff, spot with a
# soft edge, point light through amber glass (filtered shadow). Top row: rectangle, disc and
# sphere area lights (soft shadows), directional light through the open roof.
camera: { position: [0, -32, 11], look_at: [0, 1, 1.6], up: [0, 0, 1], fov: 15.5 }
image: { width: 640, height: 360, max_depth: 5, background: [0.02, 0.02, 0.03] }
lights:
  - ambient: { color: [0.06, 0.06, 0.065] }
  # bottom row
  - point: { position: [-3.6, 0.2, 1.3], color: [0.9, 0.85, 0.8] }
  - point: { position: [-1.3, 0.2, 1.2], color: [0.9, 0.85, 0.8], intensity: 0.8, inverse_square: true }
  - spot: { position: [0.6, 0.05, 1.5], point_at: [1, 1, 0.3], cone_angle: 25, penumbra_angle: 10, color: [1, 0.95, 0.85] }
  - point: { position: [2.5, 0.2, 1.4], color: [0.9, 0.9, 0.9] }
  # top row
  - rectangle: { center: [-3.2, 0.5, 3.28], size: [1.2, 0.8], normal: [0, 0, -1], samples: 8, color: [0.9, 0.85, 0.8] }
  - disc: { center: [-1.2, 0.5, 3.28], normal: [0, 0, -1], radius: 0.45, samples: 8, color: [0.8, 0.85, 0.95] }
  - sphere: { center: [0.5, 0.3, 2.9], radius: 0.2, samples: 8, color: [0.95, 0.85, 0.7] }
  - directional: { direction: [0.2, -0.25, -1], color: [1, 0.95, 0.85] }
materials:
  wall: { color: [0.85, 0.85, 0.85] }
  red: { color: [0.85, 0.2, 0.15], specular: 0.4, shininess: 40 }
  blue: { color: [0.2, 0.4, 0.85], specular: 0.4, shininess: 40 }
  amber: { color: [1, 0.6, 0.15], diffuse: 0.05, specular: 0.6, shininess: 120, reflection: 0.08, transmission: 0.85, ior: 1.5 }
objects:
  - box: { min: [-4.1, 2.0, -0.1], max: [4.1, 2.1, 3.45] }
    material: wall
  - box: { min: [-4.1, 0.0, -0.1], max: [4.1, 2.0, 0.0] }
    material: wall
  - box: { min: [-4.1, 0.0, 1.6], max: [4.1, 2.0, 1.7] }
    material: wall
  - box: { min: [-4.1, 0.0, 3.35], max: [2.0, 2.0, 3.45] }
    material: wall
  - box: { min: [-4.05, 0.0, -0.1], max: [-3.95, 2.0, 3.45] }
    material: wall
  - box: { min: [-2.05, 0.0, -0.1], max: [-1.95, 2.0, 3.45] }
    material: wall
  - box: { min: [-0.05, 0.0, -0.1], max: [0.05, 2.0, 3.45] }
    material: wall
  - box: { min: [1.95, 0.0, -0.1], max: [2.05, 2.0, 3.45] }
    material: wall
  - box: { min: [3.95, 0.0, -0.1], max: [4.05, 2.0, 3.45] }
    material: wall
  - sphere: { center: [-3, 1, 0.45], radius: 0.45 }
    material: red
  - box: { min: [-2.5, 0.5, 0.00], max: [-2.2, 0.8, 0.30] }
    material: wall
  - sphere: { center: [-1, 1, 0.45], radius: 0.45 }
    material: blue
  - box: { min: [-0.5, 0.5, 0.00], max: [-0.19999999999999996, 0.8, 0.30] }
    material: wall
  - sphere: { center: [1, 1, 0.45], radius: 0.45 }
    material: red
  - box: { min: [1.5, 0.5, 0.00], max: [1.8, 0.8, 0.30] }
    material: wall
  - sphere: { center: [3, 1, 0.45], radius: 0.45 }
    material: amber
  - box: { min: [3.5, 0.5, 0.00], max: [3.8, 0.8, 0.30] }
    material: wall
  - sphere: { center: [-3, 1, 2.15], radius: 0.45 }
    material: blue
  - box: { min: [-2.5, 0.5, 1.70], max: [-2.2, 0.8, 2.00] }
    material: wall
  - sphere: { center: [-1, 1, 2.15], radius: 0.45 }
    material: red
  - box: { min: [-0.5, 0.5, 1.70], max: [-0.19999999999999996, 0.8, 2.00] }
    material: wall
  - sphere: { center: [1, 1, 2.15], radius: 0.45 }
    material: blue
  - box: { min: [1.5, 0.5, 1.70], max: [1.8, 0.8, 2.00] }
    material: wall
  - sphere: { center: [3, 1, 2.15], radius: 0.45 }
    material: red
  - box: { min: [3.5, 0.5, 1.70], max: [3.8, 0.8, 2.00] }
    material: wall
