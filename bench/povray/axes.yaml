# Orientation check: a sphere at +x must appear on the right, a box at +z on top.
#
# Silhouette pair with axes.pov (docs/povray-comparison.md): black background, the object alone,
# lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [0, -10, 0], look_at: [0, 0, 0], up: [0, 0, 1], fov: 40 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - sphere: { center: [2, 0, 0], radius: 0.6 }
  - box: { min: [-0.3, -0.3, 1.2], max: [0.3, 0.3, 1.8] }
