// Exported by texfrac from its scene model (z mirrored: POV-Ray is left-handed).
#version 3.7;
global_settings { assumed_gamma 1.0 ambient_light rgb <1, 1, 1> max_trace_level 6 }
background { rgb <0.02, 0.025, 0.05> }
camera { perspective location <0, 1.9, -7> look_at <0, 1.45, -0> sky <0, 1, -0> right x*1 up y angle 29.999999999999996 }
light_source { <-5, 7, -6> color rgb <1, 1, 1> }
sphere { <0, 0, 0>, 1.4  pigment { rgb <0.78, 0.62, 0.3> } normal { function { 0.5 + 0.06 * sin(16 * (-3.141592653589793 + (atan2(x, -z) - -3.141592653589793 - 2 * pi * floor((atan2(x, -z) - -3.141592653589793) / (2 * pi))))) * sin(16 * atan2(y, sqrt(x * x + z * z))) } 7.5 accuracy 0.001 } finish { ambient 0.12 diffuse 0.75 brilliance 1 phong 0.5 phong_size 40 reflection 0 } matrix <1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 1.45, -0> } // sphere
mesh2 { vertex_vectors { 4, <-20, 0, -20>, <20, 0, -20>, <20, 0, 20>, <-20, 0, 20> } face_indices { 2, <0, 1, 2>, <0, 2, 3> } pigment { rgb <0.45, 0.47, 0.5> }  finish { ambient 0.15 diffuse 0.8 brilliance 1 phong 0 phong_size 40 reflection 0 } } // ground
