# Height field: a 5 x 4 gray image (hf_steps.tga, made for this check) of isolated peaks on
# a floor at 0, with a water level of 0.02 that removes the floor. Each cell is two triangles; a
# cell with one raised corner shows only the triangle holding it, so which diagonal splits the
# cells, and which image row and column go where, decide the silhouette. The scale is different
# along x and y so that swapped axes would show.
#
# Silhouette pair with hf_steps.pov (docs/povray-comparison.md): black background, the object alone,
# lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [2.5, -5, 5], look_at: [0, 0, 0.1], up: [0, 0, 1], fov: 45 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - height_field: { image: hf_steps.tga, water_level: 0.02 }
    transform: [ { scale: [4, 3, 1.2] }, { translate: [-2, -1.5, 0] } ]
