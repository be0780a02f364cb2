// sh_fragment_impl.glsl -- writes the interpolated SH colour; VTK's lighting is not used.
// Replaces VTK::Light::Impl of VTK's polydata fragment shader (before VTK's own code).
  gl_FragData[0] = vec4(shvisColorVSOutput.rgb, 1.0);
