# A box sheared and stretched by a raw matrix step (lucent: column vectors; POV-Ray: row vectors,
# so its matrix is the transpose, translation last).
#
# Silhouette pair with matrix_shear.pov (docs/povray-comparison.md): black background, the object
# alone, lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - box: { min: [-0.7, -0.7, -0.7], max: [0.7, 0.7, 0.7] }
    transform: [ { matrix: [[1, 0, 0.6, 0.1], [0.3, 1, 0, 0], [0, 0, 1.2, 0.3]] } ]
