// Depth of field pair with dof.yaml (docs/povray-comparison.md, "Depth of field"). The camera is
// lucent's right-handed, z-up one (see the handedness note there); flat white, no lights.
#version 3.7;
global_settings { assumed_gamma 1.0 }
camera {
  location <0, -8, 0> sky <0, 0, 1> up <0, 0, 1> right <-4/3, 0, 0>
  look_at <0, 0, 0> angle 40
  aperture 0.4 focal_point <0, 0, 0> blur_samples 256 confidence 0.999 variance 0
}
background { color rgb 0 }
#default { texture { pigment { color rgb 1 } finish { ambient 1 diffuse 0 } } }
sphere { <-1.2, -4, 0>, 0.35 }
sphere { <0, 0, 0>, 0.7 }
sphere { <3.5, 8, 0>, 1.4 }
