# A tilted disc with a hole (a ring).
#
# Silhouette pair with disc_hole.pov (docs/povray-comparison.md): black background, the object
# alone, lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - disc: { center: [0, 0, 0.3], normal: [0.3, -1, 0.8], radius: 1.3, inner_radius: 0.6 }
