// sh_fragment_impl.glsl -- writes the interpolated SH colour; VTK's lighting is not used.
// Replaces VTK::Light::Impl of VTK's polydata fragment shader (before VTK's own code).
  gl_FragData[0] = shvisColorVSOutput;  // alpha < 1 on glass parts only
