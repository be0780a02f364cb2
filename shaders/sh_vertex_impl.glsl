// sh_vertex_impl.glsl -- the per-vertex dot product and tonemap of the SH vertex shader.
//
// Replaces VTK::Color::Impl of VTK's polydata vertex shader (the tag is kept first).
// Colour is tonemapped per vertex and interpolated, as VTK colours vertex scalars.
//VTK::Color::Impl
  float shvisT[${n_slots}];
${gather}
  vec3 shvisRadiance = vec3(0.0);
  for (int i = 0; i < ${n_coeffs}; ++i)
  {
    float t = shvisT[i] * shvisMask[i];
    shvisRadiance += t * vec3(shvisLight[3 * i], shvisLight[3 * i + 1], shvisLight[3 * i + 2]);
  }
  float shvisAo = max(shvisT[${n_coeffs}], 0.0);
  float shvisAoFactor = shvisAoExponent > 0.0 ? pow(shvisAo, shvisAoExponent) : 1.0;
  vec3 shvisExitant = shvisAoOnly > 0.5 ? vec3(shvisAo)
                                        : shvisScale * shvisAlbedo * shvisRadiance * shvisAoFactor;
  shvisColorVSOutput = vec4(shvisTonemap(shvisExitant, shvisExposure, shvisOperator, shvisGamma), 1.0);
