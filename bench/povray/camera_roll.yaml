# A general camera: off-axis, wide (fov 80), up not perpendicular to the view and rolled; a sphere
# at +x, a box at +z, a cone at +y.
#
# Silhouette pair with camera_roll.pov (docs/povray-comparison.md): black background, the object
# alone, lit flatly by an ambient light of 1 on the default material (white, diffuse 1).
camera: { position: [3, -3.5, 2.5], look_at: [0.5, 0.5, 0.3], up: [0.5, 0.2, 1], fov: 80 }
image: { width: 320, height: 240, background: [0, 0, 0] }
lights:
  - ambient: { color: [1, 1, 1] }
objects:
  - sphere: { center: [2, 0, 0], radius: 0.6 }
  - box: { min: [-0.3, -0.3, 1.2], max: [0.3, 0.3, 1.8] }
  - cone: { base: [0, 2, -0.4], base_radius: 0.5, apex: [0, 2, 0.8] }
