# CSG difference with an isosurface: a box minus the solid side (f < -0.2) of a gyroid whose
# container is larger than the box, so only the function's own surface carves it.
#
# Silhouette pair with csg_gyroid_box.pov (docs/povray-comparison.md): black background, the object alone,
# lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - difference:
      - box: { min: [-1, -1, -1], max: [1, 1, 1] }
      - isosurface:
          function: "sin(3 * x) * cos(3 * y) + sin(3 * y) * cos(3 * z) + sin(3 * z) * cos(3 * x)"
          threshold: -0.2
          container: { box: { min: [-1.2, -1.2, -1.2], max: [1.2, 1.2, 1.2] } }
    transform: [ { rotate: [0, 0, 20] }, { translate: [0, 0, 0.3] } ]
