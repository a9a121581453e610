# Image textures (scenes/models/quadrants.png: red, green, blue and yellow quadrants with a white
# "F", so orientation shows), left to right: planar projection on a box face, spherical on a
# sphere, cylindrical on a cylinder, and mesh uv on a quad. The planar box repeats the image
# 2 x 2; the cylinder clamps (the image's edge pixels extend above and below).
camera: { position: [0, -12, 2.5], look_at: [0, 0, 1], up: [0, 0, 1], fov: 50 }
image: { width: 600, height: 240, max_depth: 4, background: [0.45, 0.5, 0.55] }
lights:
  - ambient: { color: [0.3, 0.3, 0.3] }
  - point: { position: [-3, -10, 8], color: [0.8, 0.8, 0.8] }
materials:
  floor: { color: [0.7, 0.7, 0.7] }
  planar:
    color: { image: { file: models/quadrants.png, projection: planar }, transform: [{ rotate: [90, 0, 0] }] }
  spherical:
    color: { image: { file: models/quadrants.png, projection: spherical } }
  cylindrical:
    color: { image: { file: models/quadrants.png, projection: cylindrical, wrap: clamp }, transform: [{ scale: [1, 1, 1.6] }, { translate: [0, 0, -0.8] }] }
  uv:
    color: { image: { file: models/quadrants.png } }
objects:
  - plane: { normal: [0, 0, 1] }
    material: floor
  - box: { min: [-1, -1, -1], max: [1, 1, 1] }
    transform: [{ rotate: [0, 0, 20] }, { translate: [-4.2, 0, 1] }]
    material: planar
  - sphere: { radius: 1 }
    transform: [{ rotate: [0, 0, -90] }, { translate: [-1.4, 0, 1] }]
    material: spherical
  - cylinder: { base: [0, 0, -0.8], top: [0, 0, 0.8], radius: 0.9 }
    transform: [{ rotate: [0, 0, -90] }, { translate: [1.4, 0, 1] }]
    material: cylindrical
  - mesh:
      vertices: [[-1, 0, -1], [1, 0, -1], [1, 0, 1], [-1, 0, 1]]
      triangles: [[0, 1, 2], [0, 2, 3]]
      uvs: [[0, 0], [1, 0], [1, 1], [0, 1]]
    transform: [{ translate: [4.2, 0, 1] }]
    material: uv
