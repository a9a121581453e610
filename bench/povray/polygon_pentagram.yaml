# A self-intersecting pentagram (five vertices, each edge skipping one): both renderers fill it by
# the even-odd rule, so the central pentagon is a hole (a fill-rule check).
#
# Silhouette pair with polygon_pentagram.pov (docs/povray-comparison.md): black background, the
# object alone, lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - polygon:
      vertices: [[0, 0, 0.85], [0.4996, 0, -0.6877], [-0.8084, 0, 0.2627], [0.8084, 0, 0.2627],
                 [-0.4996, 0, -0.6877]]
    transform: [ { scale: 1.5 }, { rotate: [10, 0, 25] }, { translate: [0, 0, 0.3] } ]
