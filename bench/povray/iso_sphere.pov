// Isosurface: a sphere written as an expression, x² + y² + z² - r² with a parameter r, in a
// spherical container a little larger than it.
//
// Silhouette pair with iso_sphere.yaml (docs/povray-comparison.md). The camera is lucent's right-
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
// |grad f| = 2 |q| <= 2.6 in the container.
isosurface {
  function { x * x + y * y + z * z - 1.1 * 1.1 }
  contained_by { sphere { <0, 0, 0>, 1.3 } }
  max_gradient 4 accuracy 1e-6 open
  translate <0.2, 0.1, 0.4>
}
