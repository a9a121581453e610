# Triangles: flat and smooth-shaded (vertex normals).
include: [common/studio.yaml]
objects:
  - triangle: { vertices: [[-2.5, 0, 0.2], [-0.5, 0, 0.2], [-1.5, 0, 1.8]] }
    material: red
  - triangle:
      vertices: [[0.5, 0, 0.2], [2.5, 0, 0.2], [1.5, 0, 1.8]]
      normals: [[-1, -1, -0.3], [1, -1, -0.3], [0, -1, 1]]
    material: blue
