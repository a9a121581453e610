# Cones: pointed, truncated (capped) and open.
include: [common/studio.yaml]
objects:
  - cone: { base: [-2, 0, 0], base_radius: 0.7, apex: [-2, 0, 1.8] }
    material: red
  - cone: { base: [0, 0.4, 0], base_radius: 0.8, apex: [0, 0.4, 1.2], apex_radius: 0.35 }
    material: green
  - cone: { base: [2, 0, 0], base_radius: 0.3, apex: [2, 0, 1.4], apex_radius: 0.7, open: true }
    material: blue
