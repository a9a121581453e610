# Instances: one definition (a post with a ball on top) placed three times, translated, rotated
# about an axis, and scaled non-uniformly.
#
# Silhouette pair with instances.pov (docs/povray-comparison.md): black background, the object
# alone, lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
definitions:
  post:
    - cylinder: { base: [0, 0, 0], top: [0, 0, 0.9], radius: 0.15 }
    - sphere: { center: [0, 0, 1.05], radius: 0.25 }
objects:
  - instance: post
    transform: [ { translate: [-1.2, 0, -0.4] } ]
  - instance: post
    transform: [ { rotate: { axis: [1, 0.5, 0], angle: 40 } }, { translate: [0, 0.3, -0.2] } ]
  - instance: post
    transform: [ { scale: [2, 1, 0.6] }, { rotate: [0, 0, 30] }, { translate: [1.3, 0, 0] } ]
