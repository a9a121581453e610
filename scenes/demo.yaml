# The built-in demo: what `lucent render` renders with no scene. One of each primitive of the
# native format, transforms (an ellipsoid is a scaled sphere), clipping (a hyperboloid cut by a
# box) and instancing (a ring of posts that share one definition).
camera: { position: [0, -12.5, 3.4], look_at: [0, 0, 1.1], up: [0, 0, 1], fov: 50 }
image: { width: 640, height: 400, spp: 4, max_depth: 6, background: [0.55, 0.7, 0.9] }

lights:
  - ambient: { color: [0.12, 0.12, 0.14] }
  - point: { position: [-6, -8, 12], color: [0.75, 0.72, 0.68] }
  - point: { position: [8, -4, 6], color: [0.3, 0.32, 0.36] }

materials:
  floor: { color: [0.82, 0.8, 0.74], diffuse: 0.9, reflection: 0.08 }
  mirror: { color: [0.9, 0.9, 0.95], diffuse: 0.1, specular: 0.6, shininess: 80, reflection: 0.8 }
  glass: { color: [1, 1, 1], diffuse: 0.05, specular: 0.6, shininess: 120, reflection: 0.1, transmission: 0.88, ior: 1.5 }
  red: { color: [0.85, 0.18, 0.14], specular: 0.4, shininess: 40 }
  gold: { color: [0.95, 0.7, 0.25], diffuse: 0.7, specular: 0.7, shininess: 60, reflection: 0.25 }
  blue: { color: [0.2, 0.38, 0.85], specular: 0.3, shininess: 30 }
  green: { color: [0.25, 0.7, 0.35], specular: 0.3, shininess: 30 }
  white: { color: [0.95, 0.95, 0.95], specular: 0.2 }
  teal: { color: [0.15, 0.65, 0.7], specular: 0.5, shininess: 50 }

definitions:
  post:
    - cylinder: { base: [0, 0, 0], top: [0, 0, 0.9], radius: 0.12 }
    - sphere: { center: [0, 0, 1.0], radius: 0.16 }
      material: gold

objects:
  - plane: { normal: [0, 0, 1] }
    material: floor
  - sphere: { center: [-2.6, 0.6, 1.2], radius: 1.2 }
    material: mirror
  - sphere: { center: [0.2, -2.2, 0.8], radius: 0.8 }
    material: glass
  - torus: { center: [2.9, 0.4, 0.35], major_radius: 1.0, minor_radius: 0.35 }
    material: gold
  - box: { min: [-0.6, -0.6, 0], max: [0.6, 0.6, 1.2] }
    material: red
    transform: [ { rotate: [0, 0, 30] }, { translate: [0.4, 1.9, 0] } ]
  - cone: { base: [-4.6, -1.6, 0], base_radius: 0.6, apex: [-4.6, -1.6, 1.6] }
    material: green
  - disc: { center: [2.9, 0.4, 0.002], radius: 1.6, inner_radius: 1.45 }
    material: white
  - quadric: { coefficients: [1, 1, -1, 0, 0, 0, 0, 0, 0, -0.09] }   # hyperboloid of one sheet
    clip: { box: { min: [-1, -1, 0], max: [1, 1, 1.4] } }
    material: teal
    transform: [ { translate: [-1.0, 3.6, 0] } ]
  - sphere: { radius: 1 }                                           # an ellipsoid
    material: blue
    transform: [ { scale: [0.9, 0.5, 0.35] }, { rotate: [0, 0, -25] }, { translate: [2.4, -2.6, 0.35] } ]
  - mesh:                                                           # an octahedron
      vertices: [[0, 0, 0.7], [0.5, 0, 0], [0, 0.5, 0], [-0.5, 0, 0], [0, -0.5, 0], [0, 0, -0.7]]
      triangles: [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1], [5, 2, 1], [5, 3, 2], [5, 4, 3], [5, 1, 4]]
      smooth: false
    material: glass
    transform: [ { rotate: [0, 0, 20] }, { translate: [-1.2, -3.2, 0.7] } ]
  - group:
      - instance: post
        transform: [ { translate: [-5.5, 3, 0] } ]
      - instance: post
        transform: [ { translate: [-3.5, 4, 0] } ]
      - instance: post
        transform: [ { translate: [-1.5, 5, 0] } ]
      - instance: post
        transform: [ { translate: [1.5, 5, 0] } ]
      - instance: post
        transform: [ { translate: [3.5, 4, 0] } ]
      - instance: post
        transform: [ { translate: [5.5, 3, 0] } ]
    material: white
