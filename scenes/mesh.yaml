# Meshes: an inline icosahedron (flat), the same smooth, and an OBJ file.
include: [common/studio.yaml]
definitions:
  icosahedron:
    - mesh:
        vertices: [[0, -0.526, 0.851], [0, 0.526, 0.851], [0, -0.526, -0.851], [0, 0.526, -0.851],
                   [0.851, 0, 0.526], [0.851, 0, -0.526], [-0.851, 0, 0.526], [-0.851, 0, -0.526],
                   [0.526, 0.851, 0], [0.526, -0.851, 0], [-0.526, 0.851, 0], [-0.526, -0.851, 0]]
        triangles: [[0, 4, 1], [0, 1, 6], [0, 6, 11], [0, 11, 9], [0, 9, 4], [1, 4, 8], [1, 8, 10],
                    [1, 10, 6], [6, 10, 7], [6, 7, 11], [11, 7, 2], [11, 2, 9], [9, 2, 5], [9, 5, 4],
                    [4, 5, 8], [3, 8, 5], [3, 5, 2], [3, 2, 7], [3, 7, 10], [3, 10, 8]]
        smooth: false
objects:
  - instance: icosahedron
    material: red
    transform: [ { scale: 0.8 }, { translate: [-2, 0, 0.8] } ]
  - mesh: { file: models/cube.obj, smooth: false }
    material: gold
    transform: [ { scale: 0.6 }, { rotate: [0, 0, 30] }, { translate: [0, 0.5, 0.6] } ]
  - mesh: { file: models/cube.obj, smooth: true }
    material: blue
    transform: [ { scale: 0.6 }, { rotate: [20, 0, -20] }, { translate: [2, 0, 0.9] } ]
