# Height field: the SPD sombrero with smooth shading (the silhouette must not change: smooth
# only interpolates the normals).
#
# Silhouette pair with hf_sombrero_smooth.pov (docs/povray-comparison.md): black background, the object alone,
# lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [3, -11, 1.5], look_at: [0, 0, -0.6], up: [0, 0, 1], fov: 50 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - height_field: { image: ../../../shared/scenes/spd/pov/hf000.tga, smooth: true }
    transform: [ { scale: [8, 8, 6] }, { translate: [-4, -4, -3] } ]
