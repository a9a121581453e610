# An ellipsoid: a unit sphere scaled per axis, rotated about an axis, then by Euler angles, then
# moved.
#
# Silhouette pair with transforms.pov (docs/povray-comparison.md): black background, the object
# alone, lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - sphere: { radius: 1 }
    transform: [ { scale: [1.4, 0.5, 0.7] }, { rotate: { axis: [1, 1, 0], angle: -35 } },
                 { rotate: [20, 0, 40] }, { translate: [0, 0, 0.3] } ]
