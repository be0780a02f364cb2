// sh_lights_impl.glsl -- the direct term of the lights taken out of the map.
//
// Pasted into sh_vertex_impl.glsl (its ${lights}) when a mesh is lit by K > 0 extracted
// lights: shvisDirect = sum_j (E_j / pi) C_j, C_j the light's cosine visibility over its
// disc at this vertex (mean of V max(0, n . w) over the disc's shadow rays, object frame;
// shvis.bake.light_visibility) in slot ${first_slot} + j. Uniforms:
//   float shvisLightRadiance[3 K]  E_j / pi per light, RGB interleaved (W m^-2 sr^-1)
//   int   shvisDirectOn            1 in the modes that show the lights (sh, sh_ao, bent)
  if (shvisDirectOn == 1)
  {
    for (int j = 0; j < ${n_lights}; ++j)
    {
      vec3 e = vec3(shvisLightRadiance[3 * j], shvisLightRadiance[3 * j + 1],
                    shvisLightRadiance[3 * j + 2]);
      shvisDirect += e * shvisT[${first_slot} + j];
    }
  }
