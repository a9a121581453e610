# An infinite cone (one nappe) clipped by a box that also holds the region behind the apex, where
# nothing must show. POV-Ray: a long open cone clipped by the same box.
#
# Silhouette pair with infinite_cone.pov (docs/povray-comparison.md): black background, the object
# alone, lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - infinite_cone: { apex: [0, 0, 0], axis: [0.3, -0.2, 1], half_angle: 45 }
    clip: { box: { min: [-1.2, -1.2, -0.8], max: [1.2, 1.2, 1.4] } }
