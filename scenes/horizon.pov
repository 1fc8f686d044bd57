// horizon.pov -- POV-Ray twin of horizon.sdl (written for this project), for the
// time-against-error comparison of docs/accuracy.md: the same workload (an infinite
// checkerboard plane, a mirror sphere, a glass sphere, a Phong sphere, two point lights,
// recursion depth 5). POV-Ray is left-handed: the image is mirrored, which the comparison
// allows (each renderer is measured against its own reference).
//   povray -D +Ihorizon.pov +Ohorizon.png +W320 +H240 +A0.1 +AM2 +R3 +WT2
#version 3.7;
global_settings {
  assumed_gamma 1.0        // linear shading, like sdlc
  max_trace_level 5        // SDL: maxRecursionDepth 5
  adc_bailout 0.0039       // SDL: minReflectivity / minTransparency
  ambient_light rgb 1      // SDL: globalAmbient 1 1 1
}

// SDL: vertical view angle 40 deg at 4:3 is a horizontal angle of 51.78 deg.
camera {
  location <0, 1.2, -6>
  look_at  <0, 1, 10>
  right    x*4/3
  angle    51.78
}

background { rgb <0.45, 0.6, 0.9> }

light_source { <8, 12, -8> color rgb <0.9, 0.9, 0.9> }
light_source { <-6, 8, -4> color rgb <0.4, 0.4, 0.4> }

// SDL: ambient 0.09 0.085 0.07, diffuse 0.85 0.8 0.7, checker factors 1 and 0.15, cells of 1.
// The pattern is moved half a cell down so that the plane y = 0 is not on a cell boundary.
plane { y, 0
  pigment { checker rgb <0.85, 0.8, 0.7>, rgb <0.85, 0.8, 0.7> * 0.15 translate -0.5 * y }
  finish  { ambient 0.106 diffuse 1 }
}

// mirror sphere
sphere { <-1.5, 1, 2>, 1
  pigment { rgb <0.2, 0.2, 0.2> }
  finish  { ambient 0.05 diffuse 0.2 specular 0.8 roughness 0.005 reflection 0.8 }
}

// glass sphere (SDL speedOfLight 0.67 -> ior 1.5, transparency 0.9)
sphere { <0.4, 0.5, -2.5>, 0.5
  pigment { rgbf <1, 1, 1, 0.9> }
  finish  { ambient 0.0 diffuse 0.1 specular 0.8 roughness 0.005 reflection 0.1 }
  interior { ior 1.5 }
}

// Phong sphere
sphere { <1.9, 0.7, 0.5>, 0.7
  pigment { rgb <0.9, 0.2, 0.2> }
  finish  { ambient 0.1 diffuse 0.7 specular 0.5 roughness 0.02 }
}
