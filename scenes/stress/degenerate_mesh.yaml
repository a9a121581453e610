# Degenerate triangles in a mesh: a pyramid whose triangle list also holds a zero-area triangle
# (a repeated vertex), a needle (three collinear vertices) and a sliver a millionth wide.
camera: { position: [0, -5, 2.5], look_at: [0, 0, 0.5], up: [0, 0, 1], fov: 45 }
image: { width: 160, height: 120, max_depth: 5, background: [0.5, 0.6, 0.8] }
lights:
  - ambient: { color: [0.1, 0.1, 0.1] }
  - point: { position: [-4, -5, 8], color: [0.9, 0.9, 0.9] }
objects:
  - plane: { normal: [0, 0, 1] }
    material: { color: [0.7, 0.7, 0.65] }
  - mesh:
      vertices: [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0], [0, 0, 1.5], [0, 0, 0.75], [0.000001, 0, 0.75]]
      triangles: [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4], [0, 2, 1], [0, 3, 2],
                  [0, 0, 4], [0, 5, 4], [0, 6, 5], [5, 6, 6]]
      smooth: true
    material: { color: [0.3, 0.5, 0.9], specular: 0.4, shininess: 30 }
