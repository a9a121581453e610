# Converted from cornell-box.xml (Mitsuba 3 XML) by lucent convert.
camera: { position: [0, 0, 3.9], look_at: [0, 0, 2.9], up: [0, 1, 0], fov: 39.3077 }
image: { width: 256, height: 256, spp: 64, max_depth: 8, integrator: path, rr_depth: 5, encoding: srgb, filter: { kind: gaussian, radius: 1.5 } }
materials:
  white_emitter: { two_sided: true, emission: [17, 12, 4], one_sided_emission: true, bsdf: { diffuse: { reflectance: [0.725, 0.71, 0.68] } } }
  white: { two_sided: true, bsdf: { diffuse: { reflectance: [0.725, 0.71, 0.68] } } }
  green: { two_sided: true, bsdf: { diffuse: { reflectance: [0.14, 0.45, 0.091] } } }
  red: { two_sided: true, bsdf: { diffuse: { reflectance: [0.63, 0.065, 0.05] } } }
objects:
  - polygon: { vertices: [[-0.22999999, 0.99, -0.17999999], [0.22999999, 0.99, -0.17999999], [0.22999999, 0.99, 0.2], [-0.22999999, 0.99, 0.2]] }
    material: white_emitter
  - polygon: { vertices: [[-0.99999994, -0.99999994, 1], [0.99999994, -0.99999994, 1], [0.99999994, -1, -1], [-0.99999994, -1, -1]] }
    material: white
  - polygon: { vertices: [[-0.99999994, 1, -1], [0.99999994, 1, -1], [0.99999994, 0.99999994, 1], [-0.99999994, 0.99999994, 1]] }
    material: white
  - polygon: { vertices: [[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1]] }
    material: white
  - polygon: { vertices: [[1, -0.99999994, -1], [0.99999994, -0.99999994, 1], [0.99999994, 0.99999994, 1], [1, 0.99999994, -1]] }
    material: green
  - polygon: { vertices: [[-0.99999994, -0.99999994, 1], [-1, -0.99999994, -1], [-1, 0.99999994, -1], [-0.99999994, 0.99999994, 1]] }
    material: red
  - box: { min: [-1, -1, -1], max: [1, 1, 1] }
    transform: [ { matrix: [[0.28689146, 0, -0.08771151, 0.335], [0, 0.3, 0, -0.7], [0.08771151, 0, 0.28689146, 0.38]] } ]
    material: white
  - box: { min: [-1, -1, -1], max: [1, 1, 1] }
    transform: [ { matrix: [[0.28490975, 0, 0.09394914, -0.33], [0, 0.61, 0, -0.4], [-0.09394914, 0, 0.28490975, -0.28]] } ]
    material: white

