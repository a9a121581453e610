# Constructive solid geometry: a glass lens (intersection of two spheres), a hollow sphere cut
# open by a box (its inner wall shows), a die (a rounded box: box intersected with a sphere,
# minus six pips), a union of a torus and a cylinder, and a box carved by a gyroid isosurface.
include: [common/studio.yaml]
camera: { position: [0, -8, 3.2], look_at: [0, 0, 0.9], up: [0, 0, 1], fov: 45 }
objects:
  - intersection:
      - sphere: { center: [0, 0, -1.6], radius: 2 }
      - sphere: { center: [0, 0, 1.6], radius: 2 }
    material: glass
    transform: [ { rotate: [90, 0, 0] }, { translate: [-2.3, 0, 1.1] } ]
  - difference:
      - sphere: { radius: 1 }
      - sphere: { radius: 0.85 }
        material: gold
      - box: { min: [-2, -2, 0.1], max: [2, -0.1, 2] }
    material: red
    transform: [ { rotate: [0, 0, 20] }, { translate: [0, 1.2, 1] } ]
  - difference:
      - intersection:
          - box: { min: [-0.6, -0.6, -0.6], max: [0.6, 0.6, 0.6] }
          - sphere: { radius: 0.8 }
      - sphere: { center: [0, -0.62, 0], radius: 0.12 }
      - sphere: { center: [0.62, 0.2, 0.2], radius: 0.12 }
      - sphere: { center: [0.62, -0.2, -0.2], radius: 0.12 }
      - sphere: { center: [-0.2, 0.2, 0.62], radius: 0.12 }
      - sphere: { center: [0.2, -0.2, 0.62], radius: 0.12 }
      - sphere: { center: [0, 0, 0.62], radius: 0.12 }
    material: { color: [0.95, 0.95, 0.92], specular: 0.5, shininess: 60 }
    transform: [ { rotate: [0, 0, 25] }, { translate: [2.2, -0.6, 0.6] } ]
  - union:
      - torus: { major_radius: 0.5, minor_radius: 0.15 }
      - cylinder: { base: [0, 0, -0.6], top: [0, 0, 0.6], radius: 0.2 }
    material: blue
    transform: [ { rotate: [60, 0, 0] }, { translate: [0.4, -2.2, 0.7] } ]
  - difference:
      - box: { min: [-0.5, -0.5, -0.5], max: [0.5, 0.5, 0.5] }
      - isosurface:
          function: "sin(6 * x) * cos(6 * y) + sin(6 * y) * cos(6 * z) + sin(6 * z) * cos(6 * x)"
          threshold: -0.2
          container: { box: { min: [-0.6, -0.6, -0.6], max: [0.6, 0.6, 0.6] } }
    material: gold
    transform: [ { rotate: [0, 0, 30] }, { translate: [-0.9, -2.6, 0.5] } ]
