// CSG intersection: a lens, the intersection of two spheres, nearly edge-on.
//
// Silhouette pair with csg_lens.yaml (docs/povray-comparison.md). The camera is lucent's right-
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
intersection {
  sphere { <0, 0, -0.9>, 1.3 }
  sphere { <0, 0, 0.9>, 1.3 }
  rotate <0, 70, 20> translate <0, 0, 0.3>
}
