// CSG union: a sphere, a box and a torus, each with its own transform, the union
// rotated and moved as a whole.
//
// Silhouette pair with csg_union.yaml (docs/povray-comparison.md). The camera is lucent's right-
// handed, z-up one (see the handedness note there); flat white, no lights.
#version 3.7;
#include "transforms.inc"
global_settings { assumed_gamma 1.0 }
camera {
  location <4, -8, 3.5> sky <0, 0, 1> up <0, 0, 1> right <-4/3, 0, 0>
  look_at <0, 0, 0.3> angle 38
}
background { color rgb 0 }
#default { texture { pigment { color rgb 1 } finish { ambient 1 diffuse 0 } } }
union {
  sphere { <0, 0, 0.6>, 0.7 }
  box { <-1.2, -0.4, -0.3>, <1.2, 0.4, 0.3> rotate <0, 0, 30> }
  torus { 0.9, 0.18 rotate <90, 0, 0> rotate <60, 0, 0> translate <0, 0, 0.4> }
  rotate <10, -15, 20> translate <0.2, 0, 0.2>
}
