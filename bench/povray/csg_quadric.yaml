# CSG intersection of a quadric solid (the inside of a hyperboloid of one sheet,
# x² + y² - z² < 0.15) with a sphere: a spool.
#
# Silhouette pair with csg_quadric.pov (docs/povray-comparison.md): black background, the object alone,
# lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - intersection:
      - quadric: { coefficients: [1, 1, -1, 0, 0, 0, 0, 0, 0, -0.15] }
      - sphere: { radius: 1.2 }
    transform: [ { rotate: [25, 0, 30] }, { translate: [0, 0, 0.3] } ]
