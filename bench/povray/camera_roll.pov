// A general camera: off-axis, wide (fov 80), up not perpendicular to the view and rolled; a
// sphere at +x, a box at +z, a cone at +y.
//
// Silhouette pair with camera_roll.yaml (docs/povray-comparison.md). The camera is lucent's
// right-handed, z-up one (see the handedness note there); flat white, no lights.
#version 3.7;
#include "transforms.inc"
global_settings { assumed_gamma 1.0 }
camera {
  location <3, -3.5, 2.5> sky <0.5, 0.2, 1> up <0, 0, 1> right <-4/3, 0, 0>
  look_at <0.5, 0.5, 0.3> angle 80
}
background { color rgb 0 }
#default { texture { pigment { color rgb 1 } finish { ambient 1 diffuse 0 } } }
sphere { <2, 0, 0>, 0.6 }
box { <-0.3, -0.3, 1.2>, <0.3, 0.3, 1.8> }
cone { <0, 2, -0.4>, 0.5, <0, 2, 0.8>, 0 }
