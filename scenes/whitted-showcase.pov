// whitted-showcase.pov -- POV-Ray twin of whitted-showcase.sdl (written for this project), for
// the time-against-error comparison of docs/accuracy.md. Equal workload, not equal pixels:
// the same objects (a checkerboard floor, a mirror sphere, a glass sphere, a cube with a
// spherical bite, a lens of two spheres, a torus on its rim, a wood cube, a marble sphere, a
// cone), two point lights, recursion depth 5. POV-Ray is left-handed (the image is mirrored),
// has no Cook-Torrance highlight (the torus gets a Phong one) and its wood and marble patterns
// are its own.
//   povray -D +Iwhitted-showcase.pov +Oshowcase.png +W320 +H240 +A0.1 +AM2 +R3 +WT2
#version 3.7;
global_settings {
  assumed_gamma 1.0        // linear shading, like sdlc
  max_trace_level 5        // SDL: maxRecursionDepth 5
  adc_bailout 0.01         // SDL: minReflectivity / minTransparency 0.01
  ambient_light rgb 0.6    // SDL: globalAmbient 0.6 0.6 0.6
}

// SDL: vertical view angle 40 deg at 4:3 is a horizontal angle of 51.78 deg.
camera {
  location <0, 3.2, -10>
  look_at  <0, 1, 0>
  right    x*4/3
  angle    51.78
}

background { rgb <0.08, 0.1, 0.25> }

light_source { <10, 15, -10> color rgb <0.8, 0.8, 0.8> }
light_source { <-10, 10, -5> color rgb <0.45, 0.45, 0.5> }

// checkerboard floor: cells of 0.5, factors 1 and 0.2 (SDL texture -1 defaults)
plane { y, 0
  pigment { checker rgb 0.75, rgb 0.15 scale 0.5 translate -0.25 * y }
  finish  { ambient 0.133 diffuse 1 }
}

// mirror sphere
sphere { <-2, 1, 0>, 1
  pigment { rgb 0.05 }
  finish  { ambient 0.2 diffuse 1 specular 0.8 roughness 0.005 reflection 0.85 }
}

// glass sphere
sphere { <2, 1, -1.5>, 1
  pigment { rgbf <1, 1, 1, 0.9> }
  finish  { ambient 0 diffuse 0.05 specular 0.9 roughness 0.0033 reflection 0.1 }
  interior { ior 1.5 }
}

// CSG difference: a cube with a spherical bite
difference {
  box { <-1, -1, -1>, <1, 1, 1> }
  sphere { <0, 0, 0>, 1 scale 1.1 translate <0.6, 0.6, -0.6> }
  scale 0.8 rotate y*25 translate <-4.3, 0.8, 2.5>
  pigment { rgb <0.2, 0.6, 0.6> }
  finish { ambient 0.25 diffuse 1 specular 0.4 roughness 0.025 }
}

// CSG intersection: a lens
intersection {
  sphere { <0, 0, -0.55>, 1 }
  sphere { <0, 0, 0.55>, 1 }
  rotate y*90 translate <0.3, 0.7, -3.2>
  pigment { rgb <0.7, 0.55, 0.1> }
  finish { ambient 0.17 diffuse 1 specular 0.6 roughness 0.0125 }
}

// a torus standing on its rim (SDL's generic torus: ring 1, tube 0.2)
torus { 1, 0.2
  rotate x*90 rotate y*20 translate <4.2, 1.2, 1.5>
  pigment { rgb <0.56, 0.21, 0.56> }
  finish { ambient 0.14 diffuse 1 specular 0.8 roughness 0.05 }
}

// wood cube: rings about the object's z axis, spacing 0.1
box { <-1, -1, -1>, <1, 1, 1>
  pigment { wood turbulence 0.05 color_map { [0 rgb <0.8, 0.55, 0.3>] [0.5 rgb <0.4, 0.275, 0.15>] [1 rgb <0.8, 0.55, 0.3>] } scale 0.1 }
  finish { ambient 0.15 diffuse 1 specular 0.2 roughness 0.05 }
  scale 0.9 rotate y*30 translate <0, 0.9, 3>
}

// marble sphere: veins along z
sphere { <0, 0, 0>, 1
  pigment { marble turbulence 1.5 color_map { [0 rgb 0.85] [0.5 rgb 0.3] [1 rgb 0.85] } rotate y*90 }
  finish { ambient 0.14 diffuse 1 specular 0.5 roughness 0.017 }
  scale 0.6 translate <-2.2, 0.6, -3.8>
}

// a cone on the floor (SDL's generic cone: radius 1 at z = 0, apex at z = 1)
cone { <0, 0, 0>, 1, <0, 0, 1>, 0
  scale <0.6, 0.6, 1.4> rotate x*-90 translate <2.6, 0, -4.3>
  pigment { rgb <0.7, 0.15, 0.12> }
  finish { ambient 0.14 diffuse 1 specular 0.3 roughness 0.033 }
}
