// sh_blend_impl.glsl -- blend the two keyframes around a moving part's pose.
//
// Pasted into sh_vertex_impl.glsl (its ${blend}) for a keyframed bake: slots
// 0 .. ${n_blend} - 1 hold keyframe i's transfer, AO and bent normal, slots ${second} ..
// ${second} + ${n_blend} - 1 keyframe j's; the uniform float shvisBlend is the weight of j
// (linear in the angle between the two; shvis.bake.keyframes.KeyframeBake.at).
  for (int i = 0; i < ${n_blend}; ++i)
  {
    shvisT[i] = mix(shvisT[i], shvisT[${second} + i], shvisBlend);
  }
