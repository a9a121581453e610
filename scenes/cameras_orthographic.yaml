# An orthographic camera (parallel rays, 12 units wide) on the objects of cameras.yaml: equal
# boxes stay equal in size at every distance, as in an engineering drawing.
include: [common/studio.yaml]
camera: { position: [5, -6, 4], look_at: [0, 0, 0.5], up: [0, 0, 1], projection: orthographic, view_width: 12 }
image: { width: 320, height: 240, spp: 4, background: [0.6, 0.72, 0.88] }
objects:
  - box: { min: [-0.5, -0.5, 0], max: [0.5, 0.5, 1] }
    material: red
  - box: { min: [-0.5, 2.5, 0], max: [0.5, 3.5, 1] }
    material: green
  - box: { min: [-0.5, 5.5, 0], max: [0.5, 6.5, 1] }
    material: blue
  - box: { min: [2.5, -0.5, 0], max: [3.5, 0.5, 1] }
    material: gold
  - sphere: { center: [-3, 0, 1], radius: 1 }
    material: mirror
