// Exported by texfrac from its scene model (z mirrored: POV-Ray is left-handed).
#version 3.7;
global_settings { assumed_gamma 1.0 ambient_light rgb <1, 1, 1> max_trace_level 6 }
background { rgb <0.02, 0.025, 0.05> }
camera { perspective location <0, 3.8, -11.5> look_at <0, 0.9, -0> sky <0, 1, -0> right x*1 up y angle 38 }
light_source { <-6, 9, -7> color rgb <1, 1, 1> }
sphere { <0, 0, 0>, 1  pigment { rgb <0.75, 0.08, 0.06> }  finish { ambient 0.12 diffuse 0.75 brilliance 1 phong 0.55 phong_size 60 reflection 0 } matrix <1, 0, 0, 0, 1, 0, 0, 0, 1, -2.3, 1, -0.3> } // sphere
cylinder { <0, 0, 0>, <0, 2.2, 0>, 0.8  pigment { rgb <0.12, 0.55, 0.18> } finish { ambient 0.12 diffuse 0.75 brilliance 1 phong 0.45 phong_size 40 reflection 0 } matrix <1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0.6> } // cylinder
cone { <0, 0, 0>, 1, <0, 2.3, 0>, 0  pigment { rgb <0.1, 0.22, 0.75> } finish { ambient 0.12 diffuse 0.75 brilliance 1 phong 0.5 phong_size 50 reflection 0 } matrix <1, 0, 0, 0, 1, 0, 0, 0, 1, 2.3, 0, -0.3> } // cone
mesh2 { vertex_vectors { 4, <-20, 0, -20>, <20, 0, -20>, <20, 0, 20>, <-20, 0, 20> } face_indices { 2, <0, 1, 2>, <0, 2, 3> } pigment { rgb <0.62, 0.6, 0.55> }  finish { ambient 0.15 diffuse 0.8 brilliance 1 phong 0 phong_size 40 reflection 0 } } // ground
