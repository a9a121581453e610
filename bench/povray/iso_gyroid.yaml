# Isosurface: a gyroid, sin x cos y + sin y cos z + sin z cos x = 0, clipped by a spherical
# container (radius 3.2), scaled down. Its tunnels let the background through in many places.
#
# Silhouette pair with iso_gyroid.pov (docs/povray-comparison.md): black background, the object alone,
# lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [4, -8, 3.5], look_at: [0, 0, 0.3], up: [0, 0, 1], fov: 38 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - isosurface:
      function: "sin(x) * cos(y) + sin(y) * cos(z) + sin(z) * cos(x)"
      container: { sphere: { radius: 3.2 } }
    transform: [ { scale: 0.4 }, { rotate: [0, 0, 15] }, { translate: [0, 0, 0.3] } ]
