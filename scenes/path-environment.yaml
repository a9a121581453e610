# Path tracing lit by an environment image alone (models/sky.hdr: a blue sky with a sun 40 times
# brighter, a checkered ground below the horizon). The backdrop is the only light: next-event
# estimation picks directions by the image's brightness x sin θ, so the small sun is found
# without noise. A rough gold sphere, a glass sphere and diffuse clay on a grey floor disc.
# `lucent render scenes/path-environment.yaml -o environment.png`
camera: { position: [0, -6, 1.6], look_at: [0, 0, 0.8], up: [0, 0, 1], fov: 50 }
image:
  width: 384
  height: 256
  spp: 32
  max_depth: 8
  integrator: path
  background: { environment: { file: models/sky.hdr, up: [0, 0, 1], front: [0, 1, 0] } }
  encoding: srgb
  tonemap: aces
materials:
  gold: { bsdf: { conductor: { preset: gold, alpha: 0.15 } } }
  glass: { bsdf: { dielectric: { ior: 1.5 } } }
  clay: { bsdf: { diffuse: { reflectance: [0.8, 0.45, 0.3] } } }
  floor: { bsdf: { diffuse: { reflectance: [0.5, 0.5, 0.5] } } }
objects:
  - disc: { center: [0, 0, 0], normal: [0, 0, 1], radius: 6 }
    material: floor
  - sphere: { center: [-1.5, 0, 0.9], radius: 0.9 }
    material: gold
  - sphere: { center: [1.5, 0, 0.9], radius: 0.9 }
    material: glass
  - box: { min: [-0.4, -1.8, 0], max: [0.4, -1.0, 0.8] }
    material: clay
