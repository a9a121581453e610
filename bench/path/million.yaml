# The path tracer on a mesh of a million triangles (docs/performance.md, "Single rays against
# Embree 3, continued"): a bumpy terrain (bench/path/make_million.py writes million.ply; run it
# first) under an emissive panel and a dim sky, diffuse, so nearly every bounce ray is an
# incoherent closest hit through the mesh's tree.
# `python3 bench/path/make_million.py && lucent render bench/path/million.yaml -o million.png`
camera: { position: [0, -2.5, 1.1], look_at: [0, 0.3, -0.1], up: [0, 0, 1], fov: 50 }
image: { width: 128, height: 128, spp: 4, max_depth: 6, integrator: path, rr_depth: 5, background: [0.3, 0.35, 0.45] }
materials:
  ground: { bsdf: { diffuse: { reflectance: [0.6, 0.55, 0.45] } } }
  lamp: { bsdf: { diffuse: { reflectance: [0, 0, 0] } }, emission: [8, 8, 7] }
objects:
  - mesh: { file: million.ply }
    material: ground
  - polygon: { vertices: [[-1, -1, 2.5], [-1, 1, 2.5], [1, 1, 2.5], [1, -1, 2.5]] }
    material: lamp
