// sh_fragment_dec.glsl -- receives the tonemapped per-vertex colour.
// Replaces VTK::Color::Dec of VTK's polydata fragment shader (the tag is kept first).
//VTK::Color::Dec
in vec4 shvisColorVSOutput;
