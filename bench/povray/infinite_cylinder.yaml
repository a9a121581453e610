# An infinite cylinder on a tilted axis, clipped by a box. POV-Ray: a long open cylinder clipped
# by the same box.
#
# Silhouette pair with infinite_cylinder.pov (docs/povray-comparison.md): black background, the
# object alone, lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - infinite_cylinder: { point: [0.2, 0, 0.3], axis: [1, 0.3, 0.6], radius: 0.5 }
    clip: { box: { min: [-1, -1, -0.7], max: [1, 1, 1.3] } }
