// Nested CSG with transforms at every level: (box ∩ sphere ∩ half-space) minus the union of
// three cylinders, each node and child placed by its own transform, plus a torus minus a box.
//
// Silhouette pair with csg_nested.yaml (docs/povray-comparison.md). The camera is lucent's right-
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
  difference {
    intersection {
      box { <-0.8, -0.8, -0.8>, <0.8, 0.8, 0.8> }
      sphere { <0, 0, 0>, 1.05 }
      plane { vnormalize(<1, 1, 1>), 0.9 }
      rotate <0, 0, 10>
    }
    union {
      cylinder { <-2, 0, 0>, <2, 0, 0>, 0.35 }
      cylinder { <0, -2, 0>, <0, 2, 0>, 0.35 }
      cylinder { <0, 0, -2>, <0, 0, 2>, 0.35 scale <1.3, 0.7, 1> }
      rotate <0, 15, 0>
    }
    rotate <30, 20, 10> translate <-0.6, 0, 0.4>
  }
  difference {
    torus { 0.6, 0.2 rotate <90, 0, 0> }
    box { <0, -1, -1>, <1, 0, 1> }
    rotate <-40, 0, 0> translate <1.4, -0.3, 0.1>
  }
}
