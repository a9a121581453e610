# Light leaks: every light sits inside a closed solid (a triangle-mesh cube, a box, a sphere, a
# CSG box with a spherical cavity, a rotated icosahedron), with no ambient light and a black
# background. Nothing outside may be lit: the whole picture must be exactly black.
camera: { position: [0, -9, 5], look_at: [0, 0, 0.8], up: [0, 0, 1], fov: 50 }
image: { width: 160, height: 120, max_depth: 5, background: [0, 0, 0] }
lights:
  - point: { position: [-2.5, 0, 1] }
  - point: { position: [0, 0, 0.8] }
  - point: { position: [2.5, 0, 0.8] }
  - point: { position: [0, 2.6, 1] }
  - point: { position: [-0.3, -2.5, 0.9] }
materials:
  plaster: { color: [0.9, 0.9, 0.9], diffuse: 0.9, specular: 0.5, shininess: 20 }
objects:
  - plane: { normal: [0, 0, 1] }
    material: plaster
  # A unit cube as 12 triangles sharing 8 vertices, around the first light.
  - mesh:
      vertices: [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0], [-1, -1, 2], [1, -1, 2], [1, 1, 2], [-1, 1, 2]]
      triangles: [[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4],
                  [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7]]
    material: plaster
    transform: [ { scale: 0.7 }, { rotate: [0, 0, 30] }, { translate: [-2.5, 0, 0.3] } ]
  - box: { min: [-0.6, -0.6, 0.2], max: [0.6, 0.6, 1.4] }
    material: plaster
  - sphere: { center: [2.5, 0, 0.8], radius: 0.7 }
    material: plaster
  - difference:
      - box: { min: [-0.8, -0.8, 0], max: [0.8, 0.8, 1.6] }
      - sphere: { center: [0, 0, 0.8], radius: 0.6 }
    material: plaster
    transform: [ { rotate: [0, 0, 15] }, { translate: [0, 2.6, 0.2] } ]
  - mesh:
      vertices: [[0, -0.526, 0.851], [0, 0.526, 0.851], [0, -0.526, -0.851], [0, 0.526, -0.851],
                 [0.851, 0, 0.526], [0.851, 0, -0.526], [-0.851, 0, 0.526], [-0.851, 0, -0.526],
                 [0.526, 0.851, 0], [0.526, -0.851, 0], [-0.526, 0.851, 0], [-0.526, -0.851, 0]]
      triangles: [[0, 4, 1], [0, 1, 6], [0, 6, 11], [0, 11, 9], [0, 9, 4], [1, 4, 8], [1, 8, 10],
                  [1, 10, 6], [6, 10, 7], [6, 7, 11], [11, 7, 2], [11, 2, 9], [9, 2, 5], [9, 5, 4],
                  [4, 5, 8], [3, 8, 5], [3, 5, 2], [3, 2, 7], [3, 7, 10], [3, 10, 8]]
    material: plaster
    transform: [ { scale: 0.6 }, { rotate: [20, 30, 10] }, { translate: [-0.3, -2.5, 0.9] } ]
