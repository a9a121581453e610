# Bump maps, left to right: bumps, dents, wrinkles, waves, ripples, and a height map from an
# image (the quadrants picture, whose white "F" and edges stand out). The floor has waves.
camera: { position: [0, -11, 3], look_at: [0, 0, 0.9], up: [0, 0, 1], fov: 50 }
image: { width: 600, height: 240, max_depth: 4, background: [0.5, 0.6, 0.75] }
lights:
  - ambient: { color: [0.12, 0.12, 0.14] }
  - point: { position: [-6, -8, 8], color: [0.85, 0.83, 0.8] }
materials:
  floor: { color: [0.6, 0.65, 0.7], reflection: 0.3, bump: { waves: {}, amount: 0.15, transform: [{ scale: 1.5 }] } }
  bumps: { color: [0.8, 0.3, 0.2], specular: 0.5, shininess: 40, bump: { bumps: {}, amount: 0.4, transform: [{ scale: 0.15 }] } }
  dents: { color: [0.75, 0.75, 0.78], specular: 0.7, shininess: 80, reflection: 0.3, bump: { dents: {}, amount: 1.5, transform: [{ scale: 0.2 }] } }
  wrinkles: { color: [0.3, 0.6, 0.3], specular: 0.4, shininess: 40, bump: { wrinkles: {}, amount: 0.5, transform: [{ scale: 0.6 }] } }
  waves: { color: [0.2, 0.4, 0.8], specular: 0.6, shininess: 60, bump: { waves: {}, amount: 0.15, transform: [{ scale: 0.25 }, { translate: [0, -1, 0] }] } }
  ripples: { color: [0.2, 0.6, 0.7], specular: 0.6, shininess: 60, bump: { ripples: { seed: 3 }, amount: 0.05, transform: [{ scale: 0.3 }, { translate: [-0.5, -1, -0.5] }] } }
  height_map: { color: [0.85, 0.8, 0.7], specular: 0.4, shininess: 40, bump: { image: { file: models/quadrants.png, projection: planar, encoding: linear }, amount: 0.02, transform: [{ translate: [-0.5, -0.5, 0] }, { scale: 1.4 }, { rotate: [90, 0, 0] }] } }
objects:
  - plane: { normal: [0, 0, 1] }
    material: floor
  - sphere: { radius: 0.8 }
    transform: [{ translate: [-4.5, 0, 0.8] }]
    material: bumps
  - sphere: { radius: 0.8 }
    transform: [{ translate: [-2.7, 0, 0.8] }]
    material: dents
  - sphere: { radius: 0.8 }
    transform: [{ translate: [-0.9, 0, 0.8] }]
    material: wrinkles
  - sphere: { radius: 0.8 }
    transform: [{ translate: [0.9, 0, 0.8] }]
    material: waves
  - sphere: { radius: 0.8 }
    transform: [{ translate: [2.7, 0, 0.8] }]
    material: ripples
  - box: { min: [-0.7, -0.7, -0.7], max: [0.7, 0.7, 0.7] }
    transform: [{ translate: [4.5, 0, 0.7] }]
    material: height_map
