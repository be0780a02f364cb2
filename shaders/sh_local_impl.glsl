// sh_local_impl.glsl -- a near sphere light, by the thesis' distance weighting (3.2.2).
//
// Pasted into sh_vertex_impl.glsl (its ${local}) when a mesh is lit by a near lamp: the
// lamp's SH seen from the object's origin o, shvisLocal[3 n] (object frame, RGB
// interleaved, times the mode's coefficient mask), weighted per vertex by
// w = (|c - o|^2 / |c - p|^2)^s, c = shvisLocalPos (object frame), p = vertexMC,
// |c - o|^2 = shvisLocalOriginDist2, s = shvisLocalStrength (0: the single point, 1: the
// inverse-square law). shvis.lighting.local computes the same in numpy.
    {
      vec3 shvisToLamp = shvisLocalPos - vertexMC.xyz;
      float shvisW = pow(shvisLocalOriginDist2 / max(dot(shvisToLamp, shvisToLamp), 1e-12),
                         shvisLocalStrength);
      vec3 shvisLamp = vec3(0.0);
      for (int i = 0; i < ${n_coeffs}; ++i)
      {
        shvisLamp += shvisT[i] * vec3(shvisLocal[3 * i], shvisLocal[3 * i + 1],
                                      shvisLocal[3 * i + 2]);
      }
      shvisRadiance += shvisW * shvisLamp;
    }
