// A Fresnel glass sphere (ior 1.5) in front of a glowing checkered wall and floor, no lights.
// Pair with fresnel_glass.yaml; see docs/povray-comparison.md, "Fresnel glass".
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 8 }
camera {
  location <0, -6, 1.5> sky <0, 0, 1> up <0, 0, 1> right <-4/3, 0, 0>
  look_at <0, 0, 1> angle 40
}
background { color rgb 0 }
#declare Glow = texture { pigment { checker color rgb 0.9 color rgb 0.1 scale 0.5 } finish { ambient 1 diffuse 0 } }
plane { z, 0 texture { Glow } }
plane { -y, -3 texture { Glow } }
sphere { <0, 0, 1>, 1
  material {
    texture { pigment { rgbf <1, 1, 1, 1> } finish { ambient 0 diffuse 0 reflection { 0, 1 fresnel on } conserve_energy } }
    interior { ior 1.5 }
  }
}
