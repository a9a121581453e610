// A small inline mesh: a lopsided octahedron, rotated.
//
// Silhouette pair with mesh.yaml (docs/povray-comparison.md). The camera is lucent's right-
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
mesh2 {
  vertex_vectors { 6, <0, 0, 1.3>, <1, 0, 0>, <0, 0.7, 0>, <-0.8, 0, 0>, <0, -0.9, 0.2>,
    <0, 0, -0.9> }
  face_indices { 8, <0, 1, 2>, <0, 2, 3>, <0, 3, 4>, <0, 4, 1>,
    <5, 2, 1>, <5, 3, 2>, <5, 4, 3>, <5, 1, 4> }
  rotate <0, 15, 30> translate <0, 0, 0.3> }
