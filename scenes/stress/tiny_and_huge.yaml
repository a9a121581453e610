# Scale extremes together: a ground sphere of radius 100000 under a ball of radius 0.5 and a speck
# of radius 0.001 lying on the ground in front of the camera, plus a sphere of radius 1e-5.
camera: { position: [0, -3, 0.6], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 40 }
image: { width: 160, height: 120, max_depth: 5, background: [0.5, 0.6, 0.8] }
lights:
  - ambient: { color: [0.1, 0.1, 0.1] }
  - point: { position: [-4, -5, 8], color: [0.9, 0.9, 0.9] }
materials:
  ground: { color: [0.7, 0.7, 0.65], diffuse: 0.9 }
  red: { color: [0.9, 0.2, 0.15], specular: 0.5, shininess: 40 }
objects:
  - sphere: { center: [0, 0, -100000], radius: 100000 }
    material: ground
  - sphere: { center: [0.3, 0.5, 0.5], radius: 0.5 }
    material: red
  - sphere: { center: [-0.2, -2.9, 0.59], radius: 0.001 }
    material: red
  - sphere: { center: [-0.5, 0, 0.2], radius: 0.00001 }
    material: red
