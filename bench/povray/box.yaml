# A box turned by a rotate step (x, then y, then z) and moved.
#
# Silhouette pair with box.pov (docs/povray-comparison.md): black background, the object alone,
# lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - box: { min: [-1, -0.6, -0.4], max: [1, 0.6, 0.4] }
    transform: [ { rotate: [30, 20, 10] }, { translate: [0, 0, 0.4] } ]
