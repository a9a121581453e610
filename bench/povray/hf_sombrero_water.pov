// Height field: the SPD sombrero with a water level of 0.3 (the surface below 0.3 of the full
// height is removed: the brim and the low ring vanish, the crown stays).
//
// Silhouette pair with hf_sombrero_water.yaml (docs/povray-comparison.md). The camera is lucent's right-
// handed, z-up one (see the handedness note there); flat white, no lights.
#version 3.7;
#include "transforms.inc"
global_settings { assumed_gamma 1.0 }
camera {
  location <3, -11, 1.5> sky <0, 0, 1> up <0, 0, 1> right <-4/3, 0, 0>
  look_at <0, 0, -0.6> angle 50
}
background { color rgb 0 }
#default { texture { pigment { color rgb 1 } finish { ambient 1 diffuse 0 } } }
// POV-Ray maps the image to x, z in [0, 1] with the top row at z = 1 and a pixel's height
// (a 16-bit value v) to y = v / 65536; lucent maps it to x, y in [0, 1], the top row at y = 1,
// and z = v / 65535. The scale by 65536 / 65535 makes the heights equal, and the matrix swaps
// POV-Ray's y and z so that the field lies as lucent's does (z up); then comes the scene's
// transform, the SPD sombrero's scale <8, 6, 8> translate <-4, -3, -4> written z-up.
height_field {
  tga "hf000.tga" water_level 0.3 * 65535 / 65536
  scale <1, 65536 / 65535, 1>
  matrix <1, 0, 0,  0, 0, 1,  0, 1, 0,  0, 0, 0>
  scale <8, 8, 6> translate <-4, -4, -3>
}
