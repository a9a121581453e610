# Nested CSG with transforms at every level: (box ∩ sphere ∩ half-space) minus the union of
# three cylinders, each node and child placed by its own transform, plus a torus minus a box.
#
# Silhouette pair with csg_nested.pov (docs/povray-comparison.md): black background, the object alone,
# lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - union:
      - difference:
          - intersection:
              - box: { min: [-0.8, -0.8, -0.8], max: [0.8, 0.8, 0.8] }
              - sphere: { radius: 1.05 }
              - plane: { normal: [1, 1, 1], distance: 0.9 }
            transform: [ { rotate: [0, 0, 10] } ]
          - union:
              - cylinder: { base: [-2, 0, 0], top: [2, 0, 0], radius: 0.35 }
              - cylinder: { base: [0, -2, 0], top: [0, 2, 0], radius: 0.35 }
              - cylinder: { base: [0, 0, -2], top: [0, 0, 2], radius: 0.35 }
                transform: [ { scale: [1.3, 0.7, 1] } ]
            transform: [ { rotate: [0, 15, 0] } ]
        transform: [ { rotate: [30, 20, 10] }, { translate: [-0.6, 0, 0.4] } ]
      - difference:
          - torus: { major_radius: 0.6, minor_radius: 0.2 }
          - box: { min: [0, -1, -1], max: [1, 0, 1] }
        transform: [ { rotate: [-40, 0, 0] }, { translate: [1.4, -0.3, 0.1] } ]
