// sh_lights_impl.glsl -- the direct term of the lights taken out of the map.
//
// Pasted into sh_vertex_impl.glsl (its ${lights}) when a mesh is lit by K > 0 extracted
// lights: shvisDirect = sum_j (E_j / pi) V_j max(0, n . d_j), with the vertex normal n in
// slots ${normal_slot} .. +2 (object frame; VTK declares normalMC only with its own lighting)
// and V_j in slot ${normal_slot} + 3 + j. Uniforms (object frame):
//   float shvisLightDir[3 K]       unit directions d_j towards the lights, xyz interleaved
//   float shvisLightRadiance[3 K]  E_j / pi per light, RGB interleaved (W m^-2 sr^-1)
//   int   shvisDirectOn            1 in the modes that show the lights (sh, sh_ao, bent)
  if (shvisDirectOn == 1)
  {
    vec3 shvisN = normalize(vec3(shvisT[${normal_slot}], shvisT[${normal_slot} + 1],
                                 shvisT[${normal_slot} + 2]));
    for (int j = 0; j < ${n_lights}; ++j)
    {
      vec3 d = vec3(shvisLightDir[3 * j], shvisLightDir[3 * j + 1], shvisLightDir[3 * j + 2]);
      vec3 e = vec3(shvisLightRadiance[3 * j], shvisLightRadiance[3 * j + 1],
                    shvisLightRadiance[3 * j + 2]);
      shvisDirect += e * shvisT[${normal_slot} + 3 + j] * max(dot(shvisN, d), 0.0);
    }
  }
