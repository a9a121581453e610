# A concave ten-vertex star (a simple polygon), turned out of the view plane.
#
# Silhouette pair with polygon_star.pov (docs/povray-comparison.md): black background, the object
# alone, lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - polygon:
      vertices: [[0, 0, 0.8], [0.23, 0, 0.22], [0.85, 0, 0.18], [0.37, 0, -0.2], [0.53, 0, -0.8],
                 [0, 0, -0.46], [-0.53, 0, -0.8], [-0.37, 0, -0.2], [-0.85, 0, 0.18],
                 [-0.23, 0, 0.22]]
    transform: [ { scale: 1.5 }, { rotate: [10, 0, 25] }, { translate: [0, 0, 0.3] } ]
