# An emissive mesh is a light in path mode: the cube of models/cube.obj (twelve triangles) glows
# with radiance [6, 4, 2] and lights the room around it; light sampling picks its triangles by
# area (emitted power), bounce rays that hit it count with the MIS weight. No other light.
# `lucent render scenes/path-emissive-mesh.yaml -o emissive-mesh.png`
camera: { position: [0, -7, 3], look_at: [0, 0, 0.8], up: [0, 0, 1], fov: 45 }
image:
  width: 256
  height: 192
  spp: 64
  max_depth: 6
  integrator: path
  encoding: srgb
materials:
  glow: { emission: [6, 4, 2], bsdf: { diffuse: { reflectance: [0, 0, 0] } } }
  wall: { bsdf: { diffuse: { reflectance: [0.7, 0.7, 0.7] } } }
  blue: { bsdf: { plastic: { diffuse: [0.1, 0.2, 0.7], alpha: 0.1 } } }
  copper: { bsdf: { conductor: { preset: copper, alpha: 0.05 } } }
objects:
  - plane: { normal: [0, 0, 1] }
    material: wall
  - plane: { normal: [0, -1, 0], distance: -4 }
    material: wall
  - mesh: { file: models/cube.obj }
    material: glow
    transform: [{ scale: 0.4 }, { rotate: [0, 0, 30] }, { translate: [0, 0.5, 0.4] }]
  - sphere: { center: [-1.8, 0, 0.8], radius: 0.8 }
    material: blue
  - sphere: { center: [1.8, -0.3, 0.8], radius: 0.8 }
    material: copper
