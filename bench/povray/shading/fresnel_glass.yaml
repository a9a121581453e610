# A Fresnel glass sphere (ior 1.5) in front of a glowing checkered wall and floor, no lights.
# Pair with fresnel_glass.pov; see docs/povray-comparison.md, "Fresnel glass".
camera: { position: [0, -6, 1.5], look_at: [0, 0, 1], up: [0, 0, 1], fov: 40 }
image: { width: 320, height: 240, max_depth: 8, background: [0, 0, 0] }
materials:
  glow: { diffuse: 0, emission: { checker: {}, colors: [[0.9, 0.9, 0.9], [0.1, 0.1, 0.1]], transform: [{ scale: 0.5 }] } }
  glass: { diffuse: 0, transmission: 1, ior: 1.5, fresnel: exact }
objects:
  - plane: { normal: [0, 0, 1] }
    material: glow
  - plane: { normal: [0, -1, 0], distance: -3 }
    material: glow
  - sphere: { center: [0, 0, 1], radius: 1 }
    material: glass
