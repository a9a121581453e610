// An infinite cylinder on a tilted axis, clipped by a box. POV-Ray: a long open cylinder clipped
// by the same box.
//
// Silhouette pair with infinite_cylinder.yaml (docs/povray-comparison.md). The camera is lucent's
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
#declare P = <0.2, 0, 0.3>;
#declare A = vnormalize(<1, 0.3, 0.6>);
cylinder { P - 50 * A, P + 50 * A, 0.5 open
  clipped_by { box { <-1, -1, -0.7>, <1, 1, 1.3> } } }
