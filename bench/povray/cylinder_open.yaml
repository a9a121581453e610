# A short open cylinder, its axis near the view direction: the background shows through it.
#
# Silhouette pair with cylinder_open.pov (docs/povray-comparison.md): black background, the object
# alone, lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - cylinder: { base: [-0.4, 0.6, 0], top: [0.6, -0.6, 0.2], radius: 0.6, open: true }
