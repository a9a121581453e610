// An infinite plane with a tilted normal, seen at a grazing angle: it fills the frame below a
// slanted horizon.
//
// Silhouette pair with plane_half.yaml (docs/povray-comparison.md). The camera is lucent's right-
// handed, z-up one (see the handedness note there); flat white, no lights.
#version 3.7;
#include "transforms.inc"
global_settings { assumed_gamma 1.0 }
camera {
  location <0, -8, 1> sky <0, 0, 1> up <0, 0, 1> right <-4/3, 0, 0>
  look_at <0, 0, 0.6> angle 50
}
background { color rgb 0 }
#default { texture { pigment { color rgb 1 } finish { ambient 1 diffuse 0 } } }
plane { vnormalize(<0.3, 0, 1>), -0.5 }
