// Height field: a 5 x 4 gray image (hf_steps.tga, made for this check) of isolated peaks on
// a floor at 0, with a water level of 0.02 that removes the floor. Each cell is two triangles; a
// cell with one raised corner shows only the triangle holding it, so which diagonal splits the
// cells, and which image row and column go where, decide the silhouette. The scale is different
// along x and y so that swapped axes would show.
//
// Silhouette pair with hf_steps.yaml (docs/povray-comparison.md). The camera is lucent's right-
// handed, z-up one (see the handedness note there); flat white, no lights.
#version 3.7;
#include "transforms.inc"
global_settings { assumed_gamma 1.0 }
camera {
  location <2.5, -5, 5> sky <0, 0, 1> up <0, 0, 1> right <-4/3, 0, 0>
  look_at <0, 0, 0.1> angle 45
}
background { color rgb 0 }
#default { texture { pigment { color rgb 1 } finish { ambient 1 diffuse 0 } } }
// Same mapping as hf_sombrero.pov: the scale by 65536 / 65535 equalises the heights (POV-Ray
// divides by 65536, lucent by 65535), the matrix swaps POV-Ray's y (height) and z.
height_field {
  tga "hf_steps.tga" water_level 0.02 * 65535 / 65536
  scale <1, 65536 / 65535, 1>
  matrix <1, 0, 0,  0, 0, 1,  0, 1, 0,  0, 0, 0>
  scale <4, 3, 1.2> translate <-2, -1.5, 0>
}
