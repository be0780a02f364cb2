// sh_vertex_dec.glsl -- declarations of the SH vertex shader (PRT: c = s (T . L') AO^k).
//
// Replaces VTK::Color::Dec of VTK's polydata vertex shader (the tag is kept first).
// Per-vertex inputs (generated below from the coefficient count): the transfer vector T
// (n coefficients, shvis index l(l+1)+m) followed by AO, packed as vec4 attributes
// shvisC0 .. shvisC<k-1> (attribute path) or read from a float texture (texture path).
// Uniforms, declared by VTK from the shader property's custom uniforms:
//   float shvisLight[3 n]   rotated light coefficients L' (object frame), RGB interleaved
//   float shvisMask[n]      1/0 per coefficient: all (sh, sh_ao), one band, one coefficient
//   float shvisScale        SH scale s
//   float shvisAoExponent   k: AO^k (1: unshadowed x AO, 0: shadowed T)
//   float shvisAoOnly       1: show AO as grey (display mode "ao")
//   vec3  shvisAlbedo       linear RGB albedo
//   float shvisExposure, int shvisOperator, float shvisGamma: see tonemap.glsl
//VTK::Color::Dec
${inputs}
out vec4 shvisColorVSOutput;
${tonemap}
