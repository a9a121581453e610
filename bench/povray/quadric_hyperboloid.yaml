# A hyperboloid of one sheet, x2 + y2 - z2 - 0.15 = 0, clipped by a box and tilted.
#
# Silhouette pair with quadric_hyperboloid.pov (docs/povray-comparison.md): black background, the
# object alone, lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - quadric: { coefficients: [1, 1, -1, 0, 0, 0, 0, 0, 0, -0.15] }
    clip: { box: { min: [-1, -1, -1], max: [1, 1, 1] } }
    transform: [ { rotate: [-20, 0, 0] }, { translate: [0, 0, 0.3] } ]
