# Isosurface: a torus, (sqrt(x² + y²) - 0.8)² + z² - 0.3², in a box container, tilted.
#
# Silhouette pair with iso_torus.pov (docs/povray-comparison.md): black background, the object alone,
# lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - isosurface:
      function: "(sqrt(x^2 + y^2) - 0.8)^2 + z^2 - 0.3^2"
      container: { box: { min: [-1.2, -1.2, -0.4], max: [1.2, 1.2, 0.4] } }
    transform: [ { rotate: [60, 0, 20] }, { translate: [0, 0, 0.3] } ]
