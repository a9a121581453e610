# Animation: a camera orbiting on a smooth (Catmull-Rom) track, a ball bouncing on linear tracks
# (falling, squashing on contact), a spot light sweeping across and a sun changing colour.
# Two seconds at 12 frames per second: render frames 0..24 with
#   lucent render scenes/animation.yaml --frames 0..24 -o frames/frame_####.png
animation: { fps: 12 }
camera:
  position:
    keyframes:
      - [0, [0, -8, 2.5]]
      - [0.5, [5.6, -5.6, 3]]
      - [1, [8, 0, 3.5]]
      - [1.5, [5.6, 5.6, 3]]
      - [2, [0, 8, 2.5]]
    interpolation: smooth
  look_at: [0, 0, 0.8]
  fov: { keyframes: [[0, 52], [2, 44]], interpolation: smooth, end_tangents: clamped }
image: { width: 320, height: 240, max_depth: 5, spp: 4, background: [0.6, 0.72, 0.88] }
lights:
  - ambient: { color: [0.12, 0.12, 0.14] }
  - directional:
      direction: [-0.4, 0.5, -1]
      color: { keyframes: [[0, [0.75, 0.72, 0.65]], [2, [0.8, 0.45, 0.25]]] }
      intensity: 0.8
  - spot:
      position: [0, 0, 7]
      point_at: { keyframes: [[0, [-3, -1, 0]], [2, [3, 1, 0]]], interpolation: smooth, end_tangents: clamped }
      cone_angle: 18
      penumbra_angle: 6
      color: [0.6, 0.6, 0.5]
materials:
  floor: { color: [0.8, 0.78, 0.72], diffuse: 0.9 }
  red: { color: [0.85, 0.2, 0.15], specular: 0.4, shininess: 40 }
  blue: { color: [0.2, 0.4, 0.85], specular: 0.4, shininess: 40 }
  mirror: { color: [0.9, 0.9, 0.95], diffuse: 0.1, specular: 0.5, shininess: 80, reflection: 0.8 }
objects:
  - plane: { normal: [0, 0, 1] }
    material: floor
  # The ball: a unit sphere squashed on contact, then lifted; two bounces in two seconds.
  - sphere: { radius: 0.6 }
    material: red
    transform:
      - scale:
          keyframes:
            - [0, [1, 1, 1]]
            - [0.45, [1, 1, 1]]
            - [0.5, [1.2, 1.2, 0.7]]
            - [0.55, [1, 1, 1]]
            - [1.45, [1, 1, 1]]
            - [1.5, [1.2, 1.2, 0.7]]
            - [1.55, [1, 1, 1]]
      - translate:
          keyframes:
            - [0, [0, 0, 2.1]]
            - [0.5, [0, 0, 0.42]]
            - [1, [0, 0, 2.1]]
            - [1.5, [0, 0, 0.42]]
            - [2, [0, 0, 2.1]]
  # A box turning once about its vertical axis, and a mirror sphere for reflections.
  - box: { min: [-0.5, -0.5, 0], max: [0.5, 0.5, 1] }
    material: blue
    transform:
      - rotate: { axis: [0, 0, 1], angle: { keyframes: [[0, 0], [2, 90]] } }
      - translate: [2, 1.2, 0]
  - sphere: { center: [-2, 1, 0.8], radius: 0.8 }
    material: mirror
