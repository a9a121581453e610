# Converted from cornell-anisotropic.xml (Mitsuba 3 XML) by lucent convert.
camera: { position: [0, 0, 3.9], look_at: [0, 0, 2.9], up: [0, 1, 0], fov: 39.3077 }
image: { width: 256, height: 256, spp: 64, max_depth: 8, integrator: path, rr_depth: 5, encoding: srgb, filter: { kind: gaussian, radius: 1.5 } }
materials:
  white_emitter: { two_sided: true, emission: [17, 12, 4], one_sided_emission: true, bsdf: { diffuse: { reflectance: [0.725, 0.71, 0.68] } } }
  bsdf3: { two_sided: false, bsdf: { conductor: { eta: [1.6575, 0.880405, 0.521244], k: [9.22381, 6.2695, 4.837], tint: [1, 1, 1], alpha: [0.05, 0.35] } } }
  white: { two_sided: true, bsdf: { diffuse: { reflectance: [0.725, 0.71, 0.68] } } }
  green: { two_sided: true, bsdf: { diffuse: { reflectance: [0.14, 0.45, 0.091] } } }
  red: { two_sided: true, bsdf: { diffuse: { reflectance: [0.63, 0.065, 0.05] } } }
  bsdf4: { two_sided: false, bsdf: { conductor: { eta: [0.143036, 0.375307, 1.44205], k: [3.983, 2.38556, 1.60336], tint: [1, 1, 1], alpha: [0.35, 0.05] } } }
objects:
  - polygon: { vertices: [[-0.22999999, 0.99, -0.17999999], [0.22999999, 0.99, -0.17999999], [0.22999999, 0.99, 0.2], [-0.22999999, 0.99, 0.2]] }
    material: white_emitter
  - mesh:
      vertices: [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]
      triangles: [[0, 1, 2], [0, 2, 3]]
      uvs: [[0, 0], [1, 0], [1, 1], [0, 1]]
      smooth: false
    transform: [ { matrix: [[1.2990379, -0.74999994, 0, 0], [-3.278354e-8, -5.6782756e-8, 1.5, -1], [-0.75, -1.299038, -6.556708e-8, 0]] } ]
    material: bsdf3
  - polygon: { vertices: [[-0.99999994, 1, -1], [0.99999994, 1, -1], [0.99999994, 0.99999994, 1], [-0.99999994, 0.99999994, 1]] }
    material: white
  - polygon: { vertices: [[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1]] }
    material: white
  - polygon: { vertices: [[1, -0.99999994, -1], [0.99999994, -0.99999994, 1], [0.99999994, 0.99999994, 1], [1, 0.99999994, -1]] }
    material: green
  - polygon: { vertices: [[-0.99999994, -0.99999994, 1], [-1, -0.99999994, -1], [-1, 0.99999994, -1], [-0.99999994, 0.99999994, 1]] }
    material: red
  - sphere: { center: [0, -0.45, -0.1], radius: 0.5 }
    material: bsdf4

