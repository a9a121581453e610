# Isosurface: a sphere written as an expression, x² + y² + z² - r² with a parameter r, in a
# spherical container a little larger than it.
#
# Silhouette pair with iso_sphere.pov (docs/povray-comparison.md): black background, the object alone,
# lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - isosurface:
      function: "x^2 + y^2 + z^2 - r^2"
      parameters: { r: 1.1 }
      container: { sphere: { radius: 1.3 } }
    transform: [ { translate: [0.2, 0.1, 0.4] } ]
