// CSG difference with an isosurface: a box minus the solid side (f < -0.2) of a gyroid whose
// container is larger than the box, so only the function's own surface carves it.
//
// Silhouette pair with csg_gyroid_box.yaml (docs/povray-comparison.md). The camera is lucent's right-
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
// The gyroid's gradient is at most 3 sqrt(6) = 7.4, so max_gradient 12 is safe. all_intersections:
// by default (max_trace 1) POV-Ray's isosurface reports only its first hit along a ray, and a CSG
// difference then loses the surfaces behind it (25.8% of the mask, docs/povray-comparison.md).
difference {
  box { <-1, -1, -1>, <1, 1, 1> }
  isosurface {
    function { sin(3 * x) * cos(3 * y) + sin(3 * y) * cos(3 * z) + sin(3 * z) * cos(3 * x) }
    threshold -0.2
    contained_by { box { <-1.2, -1.2, -1.2>, <1.2, 1.2, 1.2> } }
    max_gradient 12 accuracy 1e-6 all_intersections
  }
  rotate <0, 0, 20> translate <0, 0, 0.3>
}
