# Every procedural texture side by side, on spheres in a 4 x 4 grid (rows from the top, left to
# right):
#   row 1: checker, uv_checker (sphere uv), stripes, rings
#   row 2: gradient, noise (seeded), fbm, turbulence
#   row 3: marble, wood, granite, spotted (bozo)
#   row 4: cells (Worley), layers (spots over stripes), colors nesting textures (a checker of
#          marble and wood), a texture transform (stripes turned 45 degrees and squeezed)
# Each sphere is written at the origin and moved by its transform: solid textures are evaluated
# in object space, so each sphere shows the pattern around its own centre.
camera: { position: [0, -13, 0], look_at: [0, 0, 0], up: [0, 0, 1], fov: 42 }
image: { width: 480, height: 480, max_depth: 4, background: [0.3, 0.32, 0.36] }
lights:
  - ambient: { color: [0.2, 0.2, 0.22] }
  - point: { position: [-6, -12, 10], color: [0.85, 0.83, 0.8] }
materials:
  checker: { color: { checker: {}, colors: [[0.95, 0.95, 0.9], [0.15, 0.2, 0.5]], transform: [{ scale: 0.4 }] } }
  uv_checker: { color: { uv_checker: {}, colors: [[0.95, 0.95, 0.9], [0.7, 0.15, 0.1]], transform: [{ scale: [0.125, 0.25, 1] }] } }
  stripes: { color: { stripes: {}, colors: [[0.9, 0.8, 0.2], [0.2, 0.2, 0.2]], transform: [{ scale: 0.25 }] } }
  rings: { color: { rings: {}, colors: [[0.9, 0.4, 0.1], [0.1, 0.3, 0.6]], transform: [{ scale: 0.2 }, { rotate: [90, 0, 0] }] } }
  gradient: { color: { gradient: { direction: [0, 0, 1] }, color_map: [[0, [0.1, 0.1, 0.6]], [0.5, [0.9, 0.9, 0.9]], [1, [0.8, 0.2, 0.1]]], transform: [{ scale: 2 }, { translate: [0, 0, -1] }] } }
  noise: { color: { noise: { seed: 7 }, color_map: [[0.2, [0, 0, 0]], [0.8, [1, 1, 1]]], transform: [{ scale: 0.3 }] } }
  fbm: { color: { fbm: { octaves: 6, lacunarity: 2, gain: 0.5 }, color_map: [[0.25, [0.05, 0.2, 0.05]], [0.75, [0.8, 0.9, 0.6]]], transform: [{ scale: 0.5 }] } }
  turbulence: { color: { turbulence: { octaves: 5 }, color_map: [[0, [0.1, 0, 0]], [0.3, [0.9, 0.4, 0]], [0.6, [1, 1, 0.6]]], transform: [{ scale: 0.5 }] } }
  marble: { color: { marble: { turbulence: 1.5 }, color_map: [[0, [0.92, 0.9, 0.85]], [0.7, [0.75, 0.72, 0.7]], [1, [0.25, 0.25, 0.3]]], transform: [{ scale: 0.7 }] }, specular: 0.5, shininess: 60 }
  wood: { color: { wood: { turbulence: 0.3 }, color_map: [[0, [0.75, 0.5, 0.25]], [1, [0.4, 0.22, 0.08]]], transform: [{ scale: 0.12 }, { rotate: [90, 0, 0] }] } }
  granite: { color: { granite: {}, color_map: [[0, [0.85, 0.82, 0.8]], [0.5, [0.5, 0.45, 0.45]], [1, [0.1, 0.1, 0.1]]], transform: [{ scale: 0.6 }] } }
  spotted: { color: { spotted: { seed: 2 }, color_map: [[0.45, [0.95, 0.85, 0.6]], [0.55, [0.35, 0.2, 0.1]]], transform: [{ scale: 0.25 }] } }
  cells: { color: { cells: { seed: 4 }, color_map: [[0, [1, 1, 0.8]], [0.3, [0.9, 0.3, 0.1]], [0.8, [0.1, 0.05, 0.1]]], transform: [{ scale: 0.3 }] } }
  layers:
    color:
      layers:
        - { stripes: {}, colors: [[0.2, 0.5, 0.8], [0.9, 0.9, 0.9]], transform: [{ scale: 0.2 }] }
        - { checker: {}, colors: [[0.9, 0.2, 0.2], [0.9, 0.2, 0.2]], opacity: { spotted: {}, range: [-2, 2], transform: [{ scale: 0.2 }] } }
  nested:
    color:
      checker: {}
      transform: [{ scale: 0.5 }]
      colors:
        - { marble: {}, color_map: [[0, [0.95, 0.95, 0.9]], [1, [0.3, 0.3, 0.35]]], transform: [{ scale: 0.5 }] }
        - { wood: {}, color_map: [[0, [0.75, 0.5, 0.25]], [1, [0.4, 0.22, 0.08]]], transform: [{ scale: 0.1 }] }
  transformed: { color: { stripes: {}, colors: [[0.1, 0.6, 0.3], [0.95, 0.95, 0.9]], transform: [{ scale: [0.15, 1, 1] }, { rotate: [0, 45, 0] }] } }
objects:
  - sphere: { radius: 1 }
    transform: [{ translate: [-3.3, 0, 3.3] }]
    material: checker
  - sphere: { radius: 1 }
    transform: [{ translate: [-1.1, 0, 3.3] }]
    material: uv_checker
  - sphere: { radius: 1 }
    transform: [{ translate: [1.1, 0, 3.3] }]
    material: stripes
  - sphere: { radius: 1 }
    transform: [{ translate: [3.3, 0, 3.3] }]
    material: rings
  - sphere: { radius: 1 }
    transform: [{ translate: [-3.3, 0, 1.1] }]
    material: gradient
  - sphere: { radius: 1 }
    transform: [{ translate: [-1.1, 0, 1.1] }]
    material: noise
  - sphere: { radius: 1 }
    transform: [{ translate: [1.1, 0, 1.1] }]
    material: fbm
  - sphere: { radius: 1 }
    transform: [{ translate: [3.3, 0, 1.1] }]
    material: turbulence
  - sphere: { radius: 1 }
    transform: [{ translate: [-3.3, 0, -1.1] }]
    material: marble
  - sphere: { radius: 1 }
    transform: [{ translate: [-1.1, 0, -1.1] }]
    material: wood
  - sphere: { radius: 1 }
    transform: [{ translate: [1.1, 0, -1.1] }]
    material: granite
  - sphere: { radius: 1 }
    transform: [{ translate: [3.3, 0, -1.1] }]
    material: spotted
  - sphere: { radius: 1 }
    transform: [{ translate: [-3.3, 0, -3.3] }]
    material: cells
  - sphere: { radius: 1 }
    transform: [{ translate: [-1.1, 0, -3.3] }]
    material: layers
  - sphere: { radius: 1 }
    transform: [{ translate: [1.1, 0, -3.3] }]
    material: nested
  - sphere: { radius: 1 }
    transform: [{ translate: [3.3, 0, -3.3] }]
    material: transformed
