# Converted from cornell-glass.xml (Mitsuba 3 XML) by lucent convert.
camera: { position: [0, 0, 3.9], look_at: [0, 0, 2.9], up: [0, 1, 0], fov: 39.3077 }
image: { width: 256, height: 256, spp: 64, max_depth: 8, integrator: path, rr_depth: 5, encoding: srgb, filter: { kind: gaussian, radius: 1.5 } }
materials:
  white_emitter: { two_sided: true, emission: [17, 12, 4], one_sided_emission: true, bsdf: { diffuse: { reflectance: [0.725, 0.71, 0.68] } } }
  white: { two_sided: true, bsdf: { diffuse: { reflectance: [0.725, 0.71, 0.68] } } }
  green: { two_sided: true, bsdf: { diffuse: { reflectance: [0.14, 0.45, 0.091] } } }
  red: { two_sided: true, bsdf: { diffuse: { reflectance: [0.63, 0.065, 0.05] } } }
  bsdf3: { two_sided: false, bsdf: { dielectric: { ior: 1.5, exterior_ior: 1, alpha: 0, reflectance: [1, 1, 1], transmittance: [1, 1, 1] } } }
  bsdf4: { two_sided: false, bsdf: { dielectric: { ior: 1.5, exterior_ior: 1, alpha: 0.15, reflectance: [1, 1, 1], transmittance: [1, 1, 1] } } }
  bsdf5: { two_sided: false, bsdf: { thin_dielectric: { ior: 1.5, exterior_ior: 1, reflectance: [1, 1, 1], transmittance: [1, 1, 1] } } }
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
  - sphere: { center: [-0.4, -0.6, -0.1], radius: 0.4 }
    material: bsdf3
  - sphere: { center: [0.45, -0.65, 0.3], radius: 0.35 }
    material: bsdf4
  - polygon: { vertices: [[0.040192395, -1, -0.35], [0.55980766, -1, -0.65], [0.55980766, -0.100000024, -0.65], [0.040192395, -0.100000024, -0.35]] }
    material: bsdf5

