# A small inline mesh: a lopsided octahedron, rotated.
#
# Silhouette pair with mesh.pov (docs/povray-comparison.md): black background, the object alone,
# lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - mesh:
      vertices: [[0, 0, 1.3], [1, 0, 0], [0, 0.7, 0], [-0.8, 0, 0], [0, -0.9, 0.2], [0, 0, -0.9]]
      triangles: [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1],
                  [5, 2, 1], [5, 3, 2], [5, 4, 3], [5, 1, 4]]
      smooth: false
    transform: [ { rotate: [0, 15, 30] }, { translate: [0, 0, 0.3] } ]
