# Height field: the SPD sombrero with a water level of 0.3 (the surface below 0.3 of the full
# height is removed: the brim and the low ring vanish, the crown stays).
#
# Silhouette pair with hf_sombrero_water.pov (docs/povray-comparison.md): black background, the object alone,
# lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [3, -11, 1.5], look_at: [0, 0, -0.6], up: [0, 0, 1], fov: 50 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - height_field: { image: ../../../shared/scenes/spd/pov/hf000.tga, water_level: 0.3 }
    transform: [ { scale: [8, 8, 6] }, { translate: [-4, -4, -3] } ]
