# Shared by the example scenes: a camera, soft grey lighting, a floor and a few materials.
camera: { position: [0, -7, 2.2], look_at: [0, 0, 0.9], up: [0, 0, 1], fov: 45 }
image: { width: 320, height: 240, max_depth: 5, background: [0.6, 0.72, 0.88] }
lights:
  - ambient: { color: [0.15, 0.15, 0.17] }
  - point: { position: [-5, -6, 10], color: [0.7, 0.68, 0.64] }
  - point: { position: [6, -3, 5], color: [0.25, 0.27, 0.3] }
materials:
  floor: { color: [0.8, 0.78, 0.72], diffuse: 0.9 }
  red: { color: [0.85, 0.2, 0.15], specular: 0.4, shininess: 40 }
  blue: { color: [0.2, 0.4, 0.85], specular: 0.4, shininess: 40 }
  green: { color: [0.25, 0.7, 0.35], specular: 0.3, shininess: 30 }
  gold: { color: [0.95, 0.7, 0.25], diffuse: 0.7, specular: 0.7, shininess: 60, reflection: 0.25 }
  glass: { color: [1, 1, 1], diffuse: 0.05, specular: 0.6, shininess: 120, reflection: 0.1, transmission: 0.88, ior: 1.5 }
  mirror: { color: [0.9, 0.9, 0.95], diffuse: 0.1, specular: 0.5, shininess: 80, reflection: 0.8 }
objects:
  - plane: { normal: [0, 0, 1] }
    material: floor
