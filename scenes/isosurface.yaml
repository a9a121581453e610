# Isosurfaces: surfaces where a function written in the scene equals a threshold. A sphere
# written as an expression, a torus, a gyroid clipped to a sphere, and a noise-displaced blob.
include: [common/studio.yaml]
camera: { position: [0, -8, 3], look_at: [0, 0, 0.9], up: [0, 0, 1], fov: 50 }
objects:
  - isosurface:
      function: "x^2 + y^2 + z^2 - r^2"
      parameters: { r: 0.7 }
      container: { sphere: { radius: 0.8 } }
    material: red
    transform: [ { translate: [-3, 0, 0.7] } ]
  - isosurface:
      function: "(sqrt(x^2 + y^2) - 0.6)^2 + z^2 - 0.2^2"
      container: { box: { min: [-1, -1, -0.3], max: [1, 1, 0.3] } }
    material: gold
    transform: [ { rotate: [60, 0, 0] }, { translate: [-1, 0, 0.9] } ]
  - isosurface:
      function: "sin(x) * cos(y) + sin(y) * cos(z) + sin(z) * cos(x)"
      container: { sphere: { radius: 3.2 } }
    material: blue
    transform: [ { scale: 0.3 }, { translate: [1, 0.3, 1] } ]
  - isosurface:
      function: "sqrt(x^2 + y^2 + z^2) - 0.6 - 0.15 * noise3d(4 * x, 4 * y, 4 * z)"
      container: { sphere: { radius: 0.9 } }
    material: green
    transform: [ { translate: [3, 0, 0.8] } ]
