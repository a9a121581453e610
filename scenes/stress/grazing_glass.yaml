# Total internal reflection at grazing angles: a thick glass slab seen edge-on, a glass sphere and a
# glass cylinder, lit from low down, with a deep ray tree (16: each level splits into reflection and refraction) so light bounces many
# times inside.
camera: { position: [0, -6, 0.35], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 50 }
image: { width: 160, height: 120, max_depth: 16, background: [0.3, 0.35, 0.45] }
lights:
  - ambient: { color: [0.1, 0.1, 0.1] }
  - point: { position: [-6, -3, 0.5], color: [0.8, 0.8, 0.8] }
materials:
  glass: { color: [1, 1, 1], diffuse: 0, specular: 0.5, shininess: 200, reflection: 0.05, transmission: 0.95, ior: 1.8 }
  checks: { color: [0.8, 0.8, 0.8] }
objects:
  - plane: { normal: [0, 0, 1] }
    material: checks
  - box: { min: [-3, -0.5, 0.01], max: [-0.8, 0.5, 0.6] }
    material: glass
  - sphere: { center: [0.4, 0, 0.5], radius: 0.5 }
    material: glass
  - cylinder: { base: [2, 0, 0.01], top: [2, 0, 1.2], radius: 0.5 }
    material: glass
