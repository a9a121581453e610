// Soft shadows from a rectangle area light: the POV-Ray half of a pair with area_light.yaml
// (docs/povray-comparison.md, "Soft shadows"). The camera is lucent's right-handed, z-up one
// (see the handedness note there). POV-Ray's area_light spreads the light's colour over a
// 16 x 16 array across the two axis vectors (the full edges), centred on the light's location;
// jitter moves each sample within its cell, as lucent's strata do.
#version 3.7;
global_settings { assumed_gamma 1.0 ambient_light rgb 1 }
camera {
  location <0, -8, 4> sky <0, 0, 1> up <0, 0, 1> right <-4/3, 0, 0>
  look_at <0, 0, 0.6> angle 40
}
background { color rgb 0 }
light_source {
  <-1.5, -1, 4> color rgb 0.9
  area_light <2, 0, 0>, <0, 2, 0>, 16, 16
  jitter
}
#declare Matte = finish { ambient 0.1 diffuse 1 specular 0 phong 0 };
plane { z, 0 texture { pigment { color rgb 0.8 } finish { Matte } } }
sphere { <-0.6, 0.2, 0.8>, 0.8 texture { pigment { color rgb <0.85, 0.25, 0.2> } finish { Matte } } }
box { <0.7, -0.3, 0>, <1.7, 0.7, 1.2> texture { pigment { color rgb <0.25, 0.4, 0.85> } finish { Matte } } }
