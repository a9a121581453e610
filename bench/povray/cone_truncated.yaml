# A truncated cone, capped at both ends.
#
# Silhouette pair with cone_truncated.pov (docs/povray-comparison.md): black background, the
# object alone, lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - cone: { base: [0, 0, -0.5], base_radius: 1, apex: [0.4, -0.3, 1], apex_radius: 0.4 }
