# Soft shadows: a large rectangle light and a small sphere light (area lights, 8 x 8 strata each)
# over a sphere, a box and a torus; the coloured glass sphere casts a filtered, tinted shadow.
camera: { position: [0, -7.5, 3.2], look_at: [0, 0, 0.7], up: [0, 0, 1], fov: 45 }
image: { width: 480, height: 320, max_depth: 5, background: [0.55, 0.65, 0.8] }
lights:
  - ambient: { color: [0.08, 0.08, 0.09] }
  - rectangle: { center: [-2, -1.5, 5], size: [3, 2], normal: [0.3, 0.2, -1], samples: 8, color: [0.75, 0.72, 0.68] }
  - sphere: { center: [4, -1, 3], radius: 0.4, samples: 8, color: [0.35, 0.36, 0.4] }
materials:
  floor: { color: [0.85, 0.83, 0.78] }
  red: { color: [0.85, 0.2, 0.15], specular: 0.4, shininess: 40 }
  blue: { color: [0.2, 0.4, 0.85], specular: 0.4, shininess: 40 }
  gold: { color: [0.95, 0.7, 0.25], diffuse: 0.7, specular: 0.7, shininess: 60, reflection: 0.2 }
  green_glass: { color: [0.35, 0.9, 0.45], diffuse: 0.05, specular: 0.6, shininess: 120, reflection: 0.08, transmission: 0.85, ior: 1.5 }
objects:
  - plane: { normal: [0, 0, 1] }
    material: floor
  - sphere: { center: [-1.7, 0.3, 0.8], radius: 0.8 }
    material: red
  - box: { min: [-0.5, 0.8, 0], max: [0.5, 1.8, 1.6] }
    material: blue
    transform: [ { rotate: [0, 0, 30] } ]
  - torus: { center: [1.6, -0.2, 0.3], major_radius: 0.7, minor_radius: 0.3 }
    material: gold
  - sphere: { center: [0.2, -1.6, 0.5], radius: 0.5 }
    material: green_glass
