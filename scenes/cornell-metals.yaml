# Converted from cornell-metals.xml (Mitsuba 3 XML) by lucent convert.
camera: { position: [0, 0, 3.9], look_at: [0, 0, 2.9], up: [0, 1, 0], fov: 39.3077 }
image: { width: 256, height: 256, spp: 64, max_depth: 8, integrator: path, rr_depth: 5, encoding: srgb, filter: { kind: gaussian, radius: 1.5 } }
materials:
  white_emitter: { two_sided: true, emission: [17, 12, 4], one_sided_emission: true, bsdf: { diffuse: { reflectance: [0.725, 0.71, 0.68] } } }
  white: { two_sided: true, bsdf: { diffuse: { reflectance: [0.725, 0.71, 0.68] } } }
  green: { two_sided: true, bsdf: { diffuse: { reflectance: [0.14, 0.45, 0.091] } } }
  red: { two_sided: true, bsdf: { diffuse: { reflectance: [0.63, 0.065, 0.05] } } }
  bsdf3: { two_sided: false, bsdf: { conductor: { eta: [0.143036, 0.375307, 1.44205], k: [3.983, 2.38556, 1.60336], tint: [1, 1, 1], alpha: 0.2 } } }
  bsdf4: { two_sided: false, bsdf: { conductor: { eta: [0.155276, 0.116728, 0.138388], k: [4.82835, 3.12222, 2.1469], tint: [1, 1, 1], alpha: 0 } } }
  bsdf5: { two_sided: false, bsdf: { plastic: { diffuse: [0.1, 0.2, 0.6], specular: [1, 1, 1], ior: 1.49, exterior_ior: 1.000277, alpha: 0.1, nonlinear: false } } }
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
  - sphere: { center: [-0.4, -0.6, -0.2], radius: 0.4 }
    material: bsdf3
  - sphere: { center: [0.45, -0.65, 0.3], radius: 0.35 }
    material: bsdf4
  - sphere: { center: [0.2, 0.25, -0.55], radius: 0.25 }
    material: bsdf5

