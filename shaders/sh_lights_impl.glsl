// sh_lights_impl.glsl -- the direct term of the lights taken out of the map.
//
// Pasted into sh_vertex_impl.glsl (its ${lights}) when a mesh is lit by K > 0 extracted
// lights: shvisDirect = sum_j e_j D_j over the direct slots j = 0 .. ${n_lights} - 1 from
// slot ${first_slot}: D_j the lights' direct irradiance in channel j at this vertex
// (sum_k E_kc C_kc, C_kc the cosine visibility over each light's texels, object frame;
// shvis.bake.light_visibility), e_j 1/pi on channel j (shvis.render.mesh_controller).
// Uniforms:
//   float shvisLightRadiance[3 K]  e_j per slot, RGB interleaved (sr^-1)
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
