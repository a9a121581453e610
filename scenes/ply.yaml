# A PLY mesh (binary, with vertex normals and colours; made by models/make_ply.py) shown with
# its vertex colours, beside the same file in one flat colour. `lucent render
# scenes/models/color-torus.ply` renders the file on its own, framed and lit by default.
include: [common/studio.yaml]
objects:
  - mesh: { file: models/color-torus.ply }
    material: { color: { vertex_colors: {} }, specular: 0.3, shininess: 40 }
    transform: [ { rotate: [60, 0, 0] }, { translate: [-1.3, 0, 1.2] } ]
  - mesh: { file: models/color-torus.ply }
    material: gold
    transform: [ { scale: 0.7 }, { rotate: [-30, 20, 0] }, { translate: [1.6, -0.5, 0.9] } ]
