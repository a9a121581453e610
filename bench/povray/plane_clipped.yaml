# A tilted infinite plane clipped by a box: a hexagon-like slice.
#
# Silhouette pair with plane_clipped.pov (docs/povray-comparison.md): black background, the object
# alone, lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - plane: { normal: [0.2, -0.6, 0.8], distance: 0.2 }
    clip: { box: { min: [-1.2, -1.2, -1.2], max: [1.2, 1.2, 1.2] } }
