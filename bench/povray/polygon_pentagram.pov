// A self-intersecting pentagram (five vertices, each edge skipping one): both renderers fill it
// by the even-odd rule, so the central pentagon is a hole (a fill-rule check).
//
// Silhouette pair with polygon_pentagram.yaml (docs/povray-comparison.md). The camera is lucent's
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
polygon { 6, <0, 0, 0.85>, <0.4996, 0, -0.6877>, <-0.8084, 0, 0.2627>, <0.8084, 0, 0.2627>,
  <-0.4996, 0, -0.6877>, <0, 0, 0.85>
  scale 1.5 rotate <10, 0, 25> translate <0, 0, 0.3> }
