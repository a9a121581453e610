// CSG difference: a box minus a cylinder through it, turned so that the bore points
// nearly at the camera and the background shows through it.
//
// Silhouette pair with csg_box_minus_cylinder.yaml (docs/povray-comparison.md). The camera is lucent's right-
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
difference {
  box { <-1, -0.6, -0.5>, <1, 0.6, 0.5> }
  cylinder { <0, -1, 0>, <0, 1, 0>, 0.35 }
  rotate <-20, 0, 25> translate <0, 0, 0.3>
}
