# Image wrap modes on quads whose uvs run from -1 to 2 (three copies of scenes/models/quadrants.png
# across and up), left to right: repeat (the image tiled), mirror (every other copy flipped, as
# glTF's MIRRORED_REPEAT: the middle copy reads as the image, the "F" backwards in the outer
# columns and upside down in the outer rows), clamp (the image's black edge pixels extended),
# and [mirror, clamp] (u mirrored, v clamped: glTF's wrapS and wrapT).
camera: { position: [0, -12, 0], look_at: [0, 0, 0], up: [0, 0, 1], fov: 45 }
image: { width: 640, height: 200, max_depth: 2, background: [0.45, 0.5, 0.55] }
lights:
  - ambient: { color: [0.4, 0.4, 0.4] }
  - point: { position: [0, -10, 6], color: [0.7, 0.7, 0.7] }
materials:
  repeat: { color: { image: { file: models/quadrants.png, wrap: repeat } } }
  mirror: { color: { image: { file: models/quadrants.png, wrap: mirror } } }
  clamp: { color: { image: { file: models/quadrants.png, wrap: clamp } } }
  mixed: { color: { image: { file: models/quadrants.png, wrap: [mirror, clamp] } } }
definitions:
  quad:
    - mesh:
        vertices: [[-1, 0, -1], [1, 0, -1], [1, 0, 1], [-1, 0, 1]]
        triangles: [[0, 1, 2], [0, 2, 3]]
        uvs: [[-1, -1], [2, -1], [2, 2], [-1, 2]]
objects:
  - { instance: quad, transform: [{ translate: [-3.3, 0, 0] }], material: repeat }
  - { instance: quad, transform: [{ translate: [-1.1, 0, 0] }], material: mirror }
  - { instance: quad, transform: [{ translate: [1.1, 0, 0] }], material: clamp }
  - { instance: quad, transform: [{ translate: [3.3, 0, 0] }], material: mixed }
