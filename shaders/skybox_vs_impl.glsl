// skybox_vs_impl.glsl -- a full-screen quad at the far plane that passes on, per vertex,
// the world-space direction from the near to the far plane through that pixel.
//
// Replaces VTK::PositionVC::Impl of VTK's polydata vertex shader (before VTK's own code);
// the matching declaration goes in with skybox_vs_dec.glsl.
  gl_Position = vec4(vertexMC.xy, 0.999999, 1.0);
  vec4 shvisFar = inverse(MCDCMatrix) * vec4(vertexMC.xy, 1.0, 1.0);
  vec4 shvisNear = inverse(MCDCMatrix) * vec4(vertexMC.xy, -1.0, 1.0);
  shvisDirWC = shvisFar.xyz / shvisFar.w - shvisNear.xyz / shvisNear.w;
