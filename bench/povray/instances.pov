// Instances: one definition (a post with a ball on top) placed three times, translated, rotated
// about an axis, and scaled non-uniformly.
//
// Silhouette pair with instances.yaml (docs/povray-comparison.md). The camera is lucent's right-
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
#declare Post = union {
  cylinder { <0, 0, 0>, <0, 0, 0.9>, 0.15 }
  sphere { <0, 0, 1.05>, 0.25 }
}
object { Post translate <-1.2, 0, -0.4> }
object { Post Axis_Rotate_Trans(<1, 0.5, 0>, 40) translate <0, 0.3, -0.2> }
object { Post scale <2, 1, 0.6> rotate <0, 0, 30> translate <1.3, 0, 0> }
