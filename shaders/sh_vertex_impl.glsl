// sh_vertex_impl.glsl -- the per-vertex dot product and tonemap of the SH vertex shader.
//
// Replaces VTK::Color::Impl of VTK's polydata vertex shader (the tag is kept first).
// Slots: T in 0 .. n-1, AO in n, the bent normal in n+1 .. n+3, then one visibility per
// extracted light (${lights}: sh_lights_impl.glsl, empty without lights); a keyframed
// bake adds the second keyframe's T, AO and bent normal (${blend}: sh_blend_impl.glsl);
// a near lamp adds its distance-weighted SH term (${local}: sh_local_impl.glsl); mirror
// parts blend in the reflected environment by Fresnel (${reflect}: sh_reflect_impl.glsl). The colour is tonemapped
// per vertex and interpolated, as VTK colours vertex scalars; the AO mode shows AO itself
// as the display value; band and coefficient views (signed) use the diverging map.
//VTK::Color::Impl
  float shvisT[${n_slots}];
${gather}
${blend}
  float shvisAo = max(shvisT[${n_coeffs}], 0.0);
  vec3 shvisRadiance = vec3(0.0);
  if (shvisKind == 2)
  {
    vec3 shvisBent = vec3(shvisT[${n_coeffs} + 1], shvisT[${n_coeffs} + 2], shvisT[${n_coeffs} + 3]);
    float shvisLen = length(shvisBent);
    if (shvisLen > 0.5) { shvisRadiance = shvisBentRadiance(shvisBent / shvisLen); }
  }
  else
  {
${dot}
${local}
  }
  float shvisAoFactor = shvisAoPower == 0 ? 1.0
    : shvisAoPower == 1 ? shvisAo
    : pow(shvisAo, shvisAoExponent);
  vec3 shvisDirect = vec3(0.0);
${lights}
  vec3 shvisExitant = shvisScale * shvisAlbedo * (shvisRadiance * shvisAoFactor + shvisDirect);
  float shvisAlpha = 1.0;  // glass parts' opacity (sh_reflect_impl.glsl)
${reflect}
  vec3 shvisDisplay = shvisKind == 1
    ? vec3(min(shvisAo, 1.0))
    : shvisSigned
    ? shvisDiverging(shvisExitant, shvisSignedStops)
    : shvisTonemap(shvisExitant, shvisExposure, shvisOperator, shvisPowerGamma, shvisGamma,
                   shvisResponse, shvisResponseTex);
  shvisColorVSOutput = vec4(shvisDisplay, shvisAlpha);
