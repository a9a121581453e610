# A capped cylinder on a tilted axis.
#
# Silhouette pair with cylinder_capped.pov (docs/povray-comparison.md): black background, the
# object alone, lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - cylinder: { base: [-0.8, 0.3, -0.5], top: [0.9, -0.2, 1.2], radius: 0.5 }
