// A quadric with every coefficient but one non-zero (cross and linear terms): a skewed
// hyperboloid of one sheet, clipped by a box.
//
// Silhouette pair with quadric_general.yaml (docs/povray-comparison.md). The camera is lucent's
// right-handed, z-up one (see the handedness note there); flat white, no lights.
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
quadric { <1, 1.2, -1>, <0.4, 0.6, -0.3>, <0.2, 0, 0.1>, -0.2
  clipped_by { box { <-1, -1, -0.9>, <1, 1, 1.2> } } }
