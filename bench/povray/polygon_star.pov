// A concave ten-vertex star (a simple polygon), turned out of the view plane.
//
// Silhouette pair with polygon_star.yaml (docs/povray-comparison.md). The camera is lucent's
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
// POV-Ray closes a polygon by repeating its first vertex.
polygon { 11, <0, 0, 0.8>, <0.23, 0, 0.22>, <0.85, 0, 0.18>, <0.37, 0, -0.2>, <0.53, 0, -0.8>,
  <0, 0, -0.46>, <-0.53, 0, -0.8>, <-0.37, 0, -0.2>, <-0.85, 0, 0.18>, <-0.23, 0, 0.22>, <0, 0, 0.8>
  scale 1.5 rotate <10, 0, 25> translate <0, 0, 0.3> }
