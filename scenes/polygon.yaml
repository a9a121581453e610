# Polygons: a concave star, a square and a smooth-shaded (vertex normal) quad.
include: [common/studio.yaml]
objects:
  - polygon:
      vertices: [[-2, 0, 1.9], [-1.77, 0, 1.32], [-1.15, 0, 1.28], [-1.63, 0, 0.9], [-1.47, 0, 0.3],
                 [-2, 0, 0.64], [-2.53, 0, 0.3], [-2.37, 0, 0.9], [-2.85, 0, 1.28], [-2.23, 0, 1.32]]
    material: gold
  - polygon: { vertices: [[-0.6, 0, 0.2], [0.6, 0, 0.2], [0.6, 0, 1.4], [-0.6, 0, 1.4]] }
    material: red
  - polygon:
      vertices: [[1.2, 0, 0.2], [2.6, 0, 0.2], [2.6, 0, 1.4], [1.2, 0, 1.4]]
      normals: [[-0.5, -1, -0.5], [0.5, -1, -0.5], [0.5, -1, 0.5], [-0.5, -1, 0.5]]
    material: blue
