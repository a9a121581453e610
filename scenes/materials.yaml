# Materials side by side, left to right: diffuse, Phong highlight, Blinn highlight, mirror,
# coloured (gold) mirror, glass with Fresnel, absorbing (green) glass with Fresnel, emissive.
camera: { position: [0, -13, 2.8], look_at: [0, 0, 0.7], up: [0, 0, 1], fov: 50 }
image: { width: 640, height: 240, max_depth: 8, background: [0.55, 0.68, 0.85] }
lights:
  - ambient: { color: [0.12, 0.12, 0.14] }
  - point: { position: [-4, -8, 9], color: [0.8, 0.78, 0.74] }
  - point: { position: [6, -4, 4], color: [0.25, 0.27, 0.3] }
materials:
  floor: { color: { checker: {}, colors: [[0.8, 0.78, 0.72], [0.35, 0.34, 0.32]] }, diffuse: 0.9 }
  diffuse: { color: [0.85, 0.25, 0.2] }
  phong: { color: [0.2, 0.4, 0.85], specular: 0.6, shininess: 30, highlight: phong }
  blinn: { color: [0.2, 0.4, 0.85], specular: 0.6, shininess: 120, highlight: blinn }
  mirror: { color: [0.9, 0.9, 0.9], diffuse: 0.05, reflection: 0.9 }
  gold: { color: [1, 0.75, 0.3], diffuse: 0.1, specular: 0.5, shininess: 80, reflection: 0.85, reflection_color: [1, 0.78, 0.34] }
  glass: { diffuse: 0, specular: 0.6, shininess: 200, transmission: 1, ior: 1.5, fresnel: exact }
  green_glass: { diffuse: 0, specular: 0.6, shininess: 200, transmission: 1, ior: 1.5, fresnel: exact, absorption: [1.2, 0.15, 0.9] }
  glow: { color: [1, 0.8, 0.5], diffuse: 0.2, emission: [1, 0.7, 0.3] }
objects:
  - plane: { normal: [0, 0, 1] }
    material: floor
  - sphere: { center: [-5.25, 0, 0.7], radius: 0.7 }
    material: diffuse
  - sphere: { center: [-3.75, 0, 0.7], radius: 0.7 }
    material: phong
  - sphere: { center: [-2.25, 0, 0.7], radius: 0.7 }
    material: blinn
  - sphere: { center: [-0.75, 0, 0.7], radius: 0.7 }
    material: mirror
  - sphere: { center: [0.75, 0, 0.7], radius: 0.7 }
    material: gold
  - sphere: { center: [2.25, 0, 0.7], radius: 0.7 }
    material: glass
  - sphere: { center: [3.75, 0, 0.7], radius: 0.7 }
    material: green_glass
  - sphere: { center: [5.25, 0, 0.7], radius: 0.7 }
    material: glow
