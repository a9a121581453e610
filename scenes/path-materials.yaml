# The path tracer's BSDFs side by side, left to right: diffuse (checkered), rough anisotropic gold,
# smooth glass, a thin pane in front of a plastic ball, rough red plastic; lit by an emissive
# panel overhead (and a dim point light, which Whitted renders of this file use too).
# `lucent render scenes/path-materials.yaml -o path-materials.png`; with `integrator: whitted`
# every material shows its Whitted look (docs/scene-format.md, "BSDFs (path tracing)"). The
# panel's vertices run clockwise seen from above, so its front faces the floor.
camera: { position: [0, -9, 2.4], look_at: [0, 0, 0.8], up: [0, 0, 1], fov: 45 }
image:
  width: 160
  height: 120
  spp: 16
  max_depth: 8
  integrator: path
  rr_depth: 5
  clamp: 50
  background: [0.05, 0.06, 0.08]
lights:
  - point: { position: [-3, -6, 6], color: [0.6, 0.6, 0.6] }
materials:
  floor:
    bsdf: { diffuse: { reflectance: { checker: {}, colors: [[0.75, 0.73, 0.7], [0.3, 0.3, 0.3]] } } }
  clay:
    bsdf: { diffuse: { reflectance: [0.8, 0.35, 0.25] } }
  brushed_gold:
    bsdf: { conductor: { preset: gold, alpha: [0.05, 0.3] } }
  glass:
    bsdf: { dielectric: { ior: 1.5 } }
  pane:
    bsdf: { thin_dielectric: { ior: 1.5, transmittance: [0.9, 0.95, 1] } }
  red_plastic:
    bsdf: { plastic: { diffuse: [0.7, 0.08, 0.06], ior: 1.49, alpha: 0.15 } }
  white_plastic:
    bsdf: { plastic: { diffuse: [0.85, 0.85, 0.85] } }
  lamp:
    bsdf: { diffuse: { reflectance: [0, 0, 0] } }
    emission: [12, 11, 10]
objects:
  - plane: { normal: [0, 0, 1] }
    material: floor
  - sphere: { center: [-3, 0, 0.7], radius: 0.7 }
    material: clay
  - sphere: { center: [-1.5, 0.6, 0.7], radius: 0.7 }
    material: brushed_gold
  - sphere: { center: [0, 0, 0.7], radius: 0.7 }
    material: glass
  - disc: { center: [1.5, -1, 0.8], normal: [0, -1, 0], radius: 0.6 }
    material: pane
  - sphere: { center: [1.5, 0.3, 0.6], radius: 0.6 }
    material: white_plastic
  - sphere: { center: [3, 0, 0.7], radius: 0.7 }
    material: red_plastic
  - polygon: { vertices: [[-1.5, -1, 4], [-1.5, 1, 4], [1.5, 1, 4], [1.5, -1, 4]] }
    material: lamp
