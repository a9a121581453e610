// A tilted infinite plane clipped by a box: a hexagon-like slice.
//
// Silhouette pair with plane_clipped.yaml (docs/povray-comparison.md). The camera is lucent's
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
plane { vnormalize(<0.2, -0.6, 0.8>), 0.2
  clipped_by { box { <-1.2, -1.2, -1.2>, <1.2, 1.2, 1.2> } } }
