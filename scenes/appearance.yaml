# Appearance features together: a rectangle area light's soft shadows through a stained-glass
# pane whose colour and transmission are textures (the shadow is a soft, coloured checker), a
# tilted mesh panel carrying an image colour and the same image as a uv height map (the bumps
# follow the mesh's texture coordinates), a Fresnel glass sphere with Beer-Lambert absorption,
# a marble sphere, ambient occlusion in the corners, linear fog, and POV-Ray's adaptive
# antialiasing.
camera: { position: [0.5, -9, 5.5], look_at: [0.2, 0.2, 0.6], up: [0, 0, 1], fov: 46 }
image:
  width: 480
  height: 300
  max_depth: 6
  background: [0.62, 0.7, 0.8]
  adaptive: { threshold: 0.08, depth: 2 }
  fog: { linear: { color: [0.62, 0.7, 0.8], start: 10, end: 40 } }
lights:
  - ambient_occlusion: { samples: 3, max_distance: 2, color: [0.18, 0.19, 0.21] }
  - rectangle: { center: [1.2, 0.2, 6], size: [0.5, 0.5], samples: 5, color: [0.85, 0.82, 0.78] }
materials:
  floor: { color: { checker: {}, colors: [[0.85, 0.85, 0.82], [0.6, 0.62, 0.65]], transform: [{ scale: 1.5 }] } }
  stained_glass:
    color: { uv_checker: {}, colors: [[1, 0.35, 0.2], [0.25, 0.5, 1]], transform: [{ scale: 0.5 }] }
    transmission: { checker: {}, range: [0.9, 0.3], transform: [{ scale: 0.8 }] }
    diffuse: 0.15
    specular: 0.4
    shininess: 60
  panel:
    color: { image: { file: models/quadrants.png } }
    specular: 0.6
    shininess: 50
    bump: { image: { file: models/quadrants.png, encoding: linear }, amount: 0.02 }
  glass: { color: [1, 1, 1], transmission: 1, ior: 1.5, fresnel: exact, absorption: [0.9, 0.25, 0.9], diffuse: 0, specular: 0.8, shininess: 200 }
  marble: { color: { marble: { turbulence: 1.5 }, color_map: [[0, [0.92, 0.9, 0.85]], [0.7, [0.75, 0.72, 0.7]], [1, [0.25, 0.25, 0.3]]], transform: [{ scale: 0.7 }] }, specular: 0.5, shininess: 60 }
objects:
  - plane: { normal: [0, 0, 1] }
    material: floor
  - polygon: { vertices: [[0.4, 0.2, 2.2], [2.8, 0.2, 2.2], [2.8, 2.6, 2.2], [0.4, 2.6, 2.2]] }
    material: stained_glass
  - mesh:
      vertices: [[-1.6, 1.5, 0], [1.6, 1.5, 0], [1.6, 1.5, 2.4], [-1.6, 1.5, 2.4]]
      triangles: [[0, 1, 2], [0, 2, 3]]
      uvs: [[0, 0], [1, 0], [1, 1], [0, 1]]
    material: panel
    transform: [{ rotate: [-12, 0, 0] }, { translate: [-1.6, 0.6, 0] }, { rotate: [0, 0, 18] }]
  - sphere: { center: [1.4, -1.1, 0.8], radius: 0.8 }
    material: glass
  - sphere: { center: [-1.2, -1.6, 0.6], radius: 0.6 }
    material: marble
