// Isosurface: a gyroid, sin x cos y + sin y cos z + sin z cos x = 0, clipped by a spherical
// container (radius 3.2), scaled down. Its tunnels let the background through in many places.
//
// Silhouette pair with iso_gyroid.yaml (docs/povray-comparison.md). The camera is lucent's right-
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
// |grad f| <= sqrt(6) = 2.45 (each component is a sum of two products of sines and cosines).
isosurface {
  function { sin(x) * cos(y) + sin(y) * cos(z) + sin(z) * cos(x) }
  contained_by { sphere { <0, 0, 0>, 3.2 } }
  max_gradient 5 accuracy 1e-6 open
  scale 0.4 rotate <0, 0, 15> translate <0, 0, 0.3>
}
