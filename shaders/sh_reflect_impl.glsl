// sh_reflect_impl.glsl -- Fresnel-weighted mirror reflection (shvis.lighting.reflection).
//
// Pasted into sh_vertex_impl.glsl (its ${reflect}) when some part has a specular layer:
// slots ${slot} .. +2 the vertex normal, +3 f0, +4 the specular weight s, +5 the
// transmission t; v the unit direction to the eye (object frame, from the inverse of
// MCVCMatrix), F = s (F0 + (1 - F0) (1 - n . v)^5), opacity a = 1 - (1 - F) t and
// exitant = (F L_env(reflect(-v, n)) + (1 - F)(1 - t) diffuse) / a. Picture modes only.
  if (shvisKind != 1 && !shvisSigned)
  {
    vec3 shvisN = normalize(vec3(shvisT[${slot}], shvisT[${slot} + 1], shvisT[${slot} + 2]));
    vec3 shvisEye = (inverse(MCVCMatrix) * vec4(0.0, 0.0, 0.0, 1.0)).xyz;
    vec3 shvisV = normalize(shvisEye - vertexMC.xyz);
    float shvisCos = clamp(dot(shvisN, shvisV), 0.0, 1.0);
    float shvisF0 = shvisT[${slot} + 3];
    float shvisF = shvisT[${slot} + 4] * (shvisF0 + (1.0 - shvisF0) * pow(1.0 - shvisCos, 5.0));
    vec3 shvisMirror = shvisEnvRadiance(reflect(-shvisV, shvisN));
    float shvisPass = shvisT[${slot} + 5];
    shvisAlpha = 1.0 - (1.0 - shvisF) * shvisPass;
    shvisExitant = ((1.0 - shvisF) * (1.0 - shvisPass) * shvisExitant + shvisF * shvisMirror)
      / max(shvisAlpha, 1e-4);
  }
