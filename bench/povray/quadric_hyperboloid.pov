// A hyperboloid of one sheet, x2 + y2 - z2 - 0.15 = 0, clipped by a box and tilted.
//
// Silhouette pair with quadric_hyperboloid.yaml (docs/povray-comparison.md). The camera is
// lucent's right-handed, z-up one (see the handedness note there); flat white, no lights.
#version 3.7;
#include "transforms.inc"
global_settings { assumed_gamma 1.0 }
camera {
  location <4, -8, 3.5> sky <0, 0, 1> up <0, 0, 1> right <-4/3, 0, 0>
  look_at <0, 0, 0.3> angle 38
}
background { color rgb 0 }
#default { texture { pigment { color rgb 1 } finish { ambient 1 diffuse 0 } } }
// POV-Ray order: <x2, y2, z2>, <xy, xz, yz>, <x, y, z>, constant.
quadric { <1, 1, -1>, <0, 0, 0>, <0, 0, 0>, -0.15
  clipped_by { box { <-1, -1, -1>, <1, 1, 1> } }
  rotate <-20, 0, 0> translate <0, 0, 0.3> }
