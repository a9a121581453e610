# An infinite plane with a tilted normal, seen at a grazing angle: it fills the frame below a
# slanted horizon.
#
# Silhouette pair with plane_half.pov (docs/povray-comparison.md): black background, the object
# alone, lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [0, -8, 1], look_at: [0, 0, 0.6], up: [0, 0, 1], fov: 50 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - plane: { normal: [0.3, 0, 1], distance: -0.5 }
