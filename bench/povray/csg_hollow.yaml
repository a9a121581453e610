# CSG difference: a hollow sphere (a sphere minus a smaller one) cut open by a box (its top
# half removed: a bowl) and pierced at the bottom by a cylinder. Seen from above, rays pass through
# the bowl's opening and out through the hole in its thin bottom wall: for a solid sphere cut the
# same way they would hit the cylinder's bore.
#
# Silhouette pair with csg_hollow.pov (docs/povray-comparison.md): black background, the object alone,
# lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [3, -5, 6], look_at: [0, 0, -0.2], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - difference:
      - sphere: { radius: 1.2 }
      - sphere: { radius: 1.05 }
      - box: { min: [-2, -2, 0.1], max: [2, 2, 2] }
      - cylinder: { base: [0, 0, -2], top: [0, 0, 0], radius: 0.35 }
