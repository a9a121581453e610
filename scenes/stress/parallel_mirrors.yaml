# Deep reflection: two parallel mirrors 2 apart with a red ball between them, seen at a slant, at
# the largest ray depth (1000). The reflections recede without end; nothing may overflow or go NaN.
camera: { position: [-0.2, -0.9, 0.7], look_at: [0.25, 1, 0.75], up: [0, 0, 1], fov: 70 }
image: { width: 160, height: 120, max_depth: 1000, background: [0.2, 0.3, 0.5] }
lights:
  - ambient: { color: [0.1, 0.1, 0.1] }
  - point: { position: [0, 0, 2.8], color: [0.9, 0.9, 0.9] }
materials:
  mirror: { color: [1, 1, 1], diffuse: 0, specular: 0, reflection: 0.98 }
  red: { color: [0.9, 0.2, 0.15], specular: 0.5, shininess: 40 }
objects:
  - plane: { normal: [0, 0, 1] }
    material: { color: [0.7, 0.7, 0.65] }
  - box: { min: [-100, -1.05, 0], max: [100, -1, 50] }
    material: mirror
  - box: { min: [-100, 1, 0], max: [100, 1.05, 50] }
    material: mirror
  - sphere: { center: [0, 0, 0.5], radius: 0.4 }
    material: red
