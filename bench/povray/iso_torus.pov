// Isosurface: a torus, (sqrt(x² + y²) - 0.8)² + z² - 0.3², in a box container, tilted.
//
// Silhouette pair with iso_torus.yaml (docs/povray-comparison.md). The camera is lucent's right-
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
// lucent draws an isosurface outside CSG without its container's walls, so POV-Ray's is `open`.
// max_gradient is well above the function's largest gradient in the container, and accuracy
// 1e-6 (the default is 1e-3), so POV-Ray's root search is as good as it gets.
// |grad f| = 2 (distance to the core circle) <= 2 * 0.9 in the container.
isosurface {
  function { pow(sqrt(x * x + y * y) - 0.8, 2) + z * z - 0.3 * 0.3 }
  contained_by { box { <-1.2, -1.2, -0.4>, <1.2, 1.2, 0.4> } }
  max_gradient 4 accuracy 1e-6 open
  rotate <60, 0, 20> translate <0, 0, 0.3>
}
