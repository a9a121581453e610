# A sphere cut by a half-space (kept: n . q <= d), the cut facing the camera so the inside shows.
#
# Silhouette pair with sphere_clipped.pov (docs/povray-comparison.md): black background, the
# object alone, lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - sphere: { center: [0, 0, 0.3], radius: 1.2 }
    clip: { plane: { normal: [1, 0.3, 0.8], distance: 0.1 } }
