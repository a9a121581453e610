// Orientation check: a sphere at +x must appear on the right, a box at +z on top.
//
// Silhouette pair with axes.yaml (docs/povray-comparison.md). The camera is lucent's right-
// handed, z-up one (see the handedness note there); flat white, no lights.
#version 3.7;
#include "transforms.inc"
global_settings { assumed_gamma 1.0 }
camera {
  location <0, -10, 0> sky <0, 0, 1> up <0, 0, 1> right <-4/3, 0, 0>
  look_at <0, 0, 0> angle 40
}
background { color rgb 0 }
#default { texture { pigment { color rgb 1 } finish { ambient 1 diffuse 0 } } }
sphere { <2, 0, 0>, 0.6 }
box { <-0.3, -0.3, 1.2>, <0.3, 0.3, 1.8> }
