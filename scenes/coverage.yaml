# Alpha coverage in native YAML (docs/scene-format.md, "Textures": the `coverage` pattern, as
# `lucent convert` writes glTF's MASK): a leaf cut out where the image's luminance is under 0.5
# (scenes/models/quadrants.png read linear: its red, green and blue quadrants go, the yellow one
# and the white "F" stay) casts the same cut-out shadow from the sun, in both integrators.
camera: { position: [0, -6, 4.5], look_at: [0, 0, 0.6], up: [0, 0, 1], fov: 45 }
image: { width: 480, height: 320, integrator: path, spp: 16, max_depth: 6 }
lights:
  - ambient: { color: [0.1, 0.1, 0.1] }
  - directional: { direction: [-0.3, 0.5, -1], color: [2.5, 2.4, 2.3] }
materials:
  floor: { color: [0.7, 0.7, 0.7] }
  leaf:
    color: { image: { file: models/quadrants.png } }
    two_sided: true
    bsdf:
      metallic_roughness:
        base_color: { image: { file: models/quadrants.png } }
        metallic: 0
        alpha: 0.5
        opacity: { coverage: { image: { file: models/quadrants.png, encoding: linear }, cutoff: 0.5 } }
objects:
  - plane: { normal: [0, 0, 1] }
    material: floor
  - mesh:
      vertices: [[-1.2, -1.2, 0], [1.2, -1.2, 0], [1.2, 1.2, 0], [-1.2, 1.2, 0]]
      triangles: [[0, 1, 2], [0, 2, 3]]
      uvs: [[0, 0], [1, 0], [1, 1], [0, 1]]
    transform: [{ rotate: [15, 0, 0] }, { translate: [0.4, 0, 1.4] }]
    material: leaf
