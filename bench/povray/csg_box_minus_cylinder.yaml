# CSG difference: a box minus a cylinder through it, turned so that the bore points
# nearly at the camera and the background shows through it.
#
# Silhouette pair with csg_box_minus_cylinder.pov (docs/povray-comparison.md): black background, the object alone,
# lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - difference:
      - box: { min: [-1, -0.6, -0.5], max: [1, 0.6, 0.5] }
      - cylinder: { base: [0, -1, 0], top: [0, 1, 0], radius: 0.35 }
    transform: [ { rotate: [-20, 0, 25] }, { translate: [0, 0, 0.3] } ]
