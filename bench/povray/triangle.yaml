# A single triangle in general position.
#
# Silhouette pair with triangle.pov (docs/povray-comparison.md): black background, the object
# alone, lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - triangle: { vertices: [[-1.2, 0.3, -0.3], [1.3, -0.4, 0.1], [0.1, 0.5, 1.6]] }
