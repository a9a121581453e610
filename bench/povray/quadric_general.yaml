# A quadric with every coefficient but one non-zero (cross and linear terms): a skewed hyperboloid
# of one sheet, clipped by a box.
#
# Silhouette pair with quadric_general.pov (docs/povray-comparison.md): black background, the
# object alone, lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - quadric: { coefficients: [1, 1.2, -1, 0.4, 0.6, -0.3, 0.2, 0, 0.1, -0.2] }
    clip: { box: { min: [-1, -1, -0.9], max: [1, 1, 1.2] } }
