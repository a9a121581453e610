# A torus on a tilted axis, the hole in view. POV-Ray tori lie around y: Reorient_Trans turns y
# onto the axis.
#
# Silhouette pair with torus.pov (docs/povray-comparison.md): black background, the object alone,
# lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - torus: { center: [0, 0, 0.3], axis: [0.4, -1, 1.2], major_radius: 1.1, minor_radius: 0.3 }
