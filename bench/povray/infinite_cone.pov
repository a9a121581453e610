// An infinite cone (one nappe) clipped by a box that also holds the region behind the apex, where
// nothing must show. POV-Ray: a long open cone clipped by the same box.
//
// Silhouette pair with infinite_cone.yaml (docs/povray-comparison.md). The camera is lucent's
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
#declare A = vnormalize(<0.3, -0.2, 1>);
cone { <0, 0, 0>, 0, 50 * A, 50 * tan(radians(45)) open
  clipped_by { box { <-1.2, -1.2, -0.8>, <1.2, 1.2, 1.4> } } }
