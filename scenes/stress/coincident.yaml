# Coincident and nearly coincident surfaces: two boxes sharing a face, a sphere inside an equal
# sphere, a floor with a second floor 0.0001 above it, and two triangles in one plane.
camera: { position: [0, -6, 3], look_at: [0, 0, 0.5], up: [0, 0, 1], fov: 45 }
image: { width: 160, height: 120, max_depth: 5, background: [0.5, 0.6, 0.8] }
lights:
  - ambient: { color: [0.1, 0.1, 0.1] }
  - point: { position: [-4, -5, 8], color: [0.9, 0.9, 0.9] }
materials:
  low: { color: [0.9, 0.1, 0.1] }
  high: { color: [0.1, 0.8, 0.2] }
objects:
  - plane: { normal: [0, 0, 1] }
    material: low
  - plane: { normal: [0, 0, 1], distance: 0.0001 }
    material: high
  - box: { min: [-2, -0.5, 0], max: [-1, 0.5, 1] }
    material: low
  - box: { min: [-1, -0.5, 0], max: [0, 0.5, 1] }
    material: high
  - sphere: { center: [1.2, 0, 0.6], radius: 0.6 }
    material: low
  - sphere: { center: [1.2, 0, 0.6], radius: 0.6 }
    material: high
  - triangle: { vertices: [[2, -1, 1.5], [3, -1, 1.5], [2, 1, 2]] }
    material: low
  - triangle: { vertices: [[2, -1, 1.5], [3, -1, 1.5], [3, 1, 2]] }
    material: high
