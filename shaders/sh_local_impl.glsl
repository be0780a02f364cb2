// sh_local_impl.glsl -- near sphere lights, by the thesis' distance weighting (3.2.2).
//
// Pasted into sh_vertex_impl.glsl (its ${local}) when a mesh is lit by ${n_lamps} near
// lamps: lamp k's SH seen from the object's origin o, shvisLocal[3 n k ..] (object frame,
// RGB interleaved, times the mode's coefficient mask), weighted per vertex by
// w = (|c - o|^2 / |c - p|^2)^s, c = shvisLocalPos[3 k ..] (object frame), p = vertexMC,
// |c - o|^2 = shvisLocalOriginDist2[k], s = shvisLocalStrength (0: the single point, 1:
// the inverse-square law). shvis.lighting.local computes the same in numpy.
    for (int k = 0; k < ${n_lamps}; ++k)
    {
      vec3 shvisLampPos = vec3(shvisLocalPos[3 * k], shvisLocalPos[3 * k + 1],
                               shvisLocalPos[3 * k + 2]);
      vec3 shvisToLamp = shvisLampPos - vertexMC.xyz;
      float shvisW = pow(shvisLocalOriginDist2[k] / max(dot(shvisToLamp, shvisToLamp), 1e-12),
                         shvisLocalStrength);
      vec3 shvisLamp = vec3(0.0);
      int shvisBase = 3 * ${n_coeffs} * k;
      for (int i = 0; i < ${n_coeffs}; ++i)
      {
        shvisLamp += shvisT[i] * vec3(shvisLocal[shvisBase + 3 * i],
                                      shvisLocal[shvisBase + 3 * i + 1],
                                      shvisLocal[shvisBase + 3 * i + 2]);
      }
      shvisRadiance += shvisW * shvisLamp;
    }
