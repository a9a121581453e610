// CSG difference: a hollow sphere (a sphere minus a smaller one) cut open by a box (its top
// half removed: a bowl) and pierced at the bottom by a cylinder. Seen from above, rays pass through
// the bowl's opening and out through the hole in its thin bottom wall: for a solid sphere cut the
// same way they would hit the cylinder's bore.
//
// Silhouette pair with csg_hollow.yaml (docs/povray-comparison.md). The camera is lucent's right-
// handed, z-up one (see the handedness note there); flat white, no lights.
#version 3.7;
#include "transforms.inc"
global_settings { assumed_gamma 1.0 }
camera {
  location <3, -5, 6> sky <0, 0, 1> up <0, 0, 1> right <-4/3, 0, 0>
  look_at <0, 0, -0.2> angle 38
}
background { color rgb 0 }
#default { texture { pigment { color rgb 1 } finish { ambient 1 diffuse 0 } } }
difference {
  sphere { <0, 0, 0>, 1.2 }
  sphere { <0, 0, 0>, 1.05 }
  box { <-2, -2, 0.1>, <2, 2, 2> }
  cylinder { <0, 0, -2>, <0, 0, 0>, 0.35 }
}
