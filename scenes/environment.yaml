# An environment image (models/sky.hdr, written by models/make_environment.py): a blue sky with a
# sun, a checkered ground below the horizon. Eye rays see it behind the objects; the mirror and
# the glass sphere show it reflected and refracted. sRGB output with ACES tone mapping: the
# image is high dynamic range (the sun is 40 times brighter than the sky).
camera: { position: [0, -6, 1.2], look_at: [0, 0, 1], up: [0, 0, 1], fov: 55 }
image:
  width: 384
  height: 256
  spp: 4
  max_depth: 6
  background: { environment: { file: models/sky.hdr, up: [0, 0, 1], front: [0, 1, 0] } }
  encoding: srgb
  tonemap: aces
lights:
  - ambient: { color: [0.25, 0.3, 0.35] }
  - point: { position: [5, 5, 5], color: [0.9, 0.85, 0.75] }
materials:
  mirror: { color: [0.9, 0.9, 0.95], diffuse: 0.05, specular: 0.5, shininess: 80, reflection: 0.9 }
  glass: { color: [1, 1, 1], diffuse: 0.02, specular: 0.6, shininess: 120, reflection: 0.08, transmission: 0.9, ior: 1.5 }
  clay: { color: [0.8, 0.45, 0.3], specular: 0.3, shininess: 30 }
objects:
  - sphere: { center: [-1.3, 0, 1], radius: 1 }
    material: mirror
  - sphere: { center: [1.3, 0, 1], radius: 1 }
    material: glass
  - box: { min: [-0.4, -2.2, 0], max: [0.4, -1.4, 0.8] }
    material: clay
