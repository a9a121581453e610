# An open truncated cone (a funnel) pointing at the camera: the background shows through the
# narrow end.
#
# Silhouette pair with cone_open.pov (docs/povray-comparison.md): black background, the object
# alone, lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - cone: { base: [-0.3, 0.6, -0.2], base_radius: 0.35, apex: [0.3, -0.6, 0.4], apex_radius: 1,
            open: true }
