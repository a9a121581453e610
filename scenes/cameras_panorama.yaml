# A 360 x 180 degree equirectangular panorama from among the objects of cameras.yaml: the image
# centre looks along the view direction, the left and right edges behind; the floor fills the
# bottom half. Equirectangular images are twice as wide as they are high.
include: [common/studio.yaml]
camera: { position: [1, 1.5, 1.5], look_at: [0, 5, 1.5], up: [0, 0, 1], projection: panorama }
image: { width: 480, height: 240, spp: 4, background: { sky: { zenith: [0.15, 0.3, 0.8], horizon: [0.75, 0.85, 1] } } }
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
