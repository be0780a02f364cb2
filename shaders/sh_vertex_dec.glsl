// sh_vertex_dec.glsl -- declarations of the SH vertex shader (PRT: c = s rho (T . L') AO^k).
//
// Replaces VTK::Color::Dec of VTK's polydata vertex shader (the tag is kept first).
// Per-vertex inputs (generated below from the coefficient count): the transfer vector T
// (n coefficients, shvis index l(l+1)+m), then AO, then the bent normal (3), packed as
// vec4 attributes shvisC0 .. shvisC<k-1> (attribute path) or read from a float texture
// (texture path). Uniforms, declared by VTK from the shader property's custom uniforms:
//   float shvisLight[3 n]      rotated light L' (object frame) times the mode's 0/1 mask
//                              per coefficient, RGB interleaved, linear radiance
//   float shvisZonal[lmax+1]   (1/pi) sqrt(4 pi/(2l+1)) z_l: clamped-cosine band weights
//                              of the unshadowed transfer along the bent normal
//   float shvisAoExponent      k of AO^k (applied where shvisAoPower is 2)
//   float shvisScale           SH scale s
//   vec3  shvisAlbedo          linear RGB albedo rho
//   float shvisExposure, float shvisGamma: see tonemap.glsl; sampler2D shvisResponseTex
//   float shvisSignedStops     -log2 of the signed views' scale top (shade.signed_scale_top)
//   (declared here): the response LUT;
//   ${reflect_dec}: the environment texture of mirror parts (sh_reflect_dec.glsl) or empty
// Compile-time constants (${variant}, shvis.render.variant.ShadingVariant: a display
// state's branches, folded by the compiler instead of run masked on uniforms):
//   int  shvisKind             0: T . L' (sh, sh_ao, band, coeff), 1: AO grey, 2: bent
//   bool shvisSigned           band / coefficient view, shown with the diverging map
//   int  shvisAoPower          what multiplies the radiance: 0 nothing, 1 AO, 2 AO^k
//   int shvisOperator, bool shvisPowerGamma, bool shvisResponse: see tonemap.glsl
//VTK::Color::Dec
${variant}
${inputs}
uniform sampler2D shvisResponseTex;
${reflect_dec}
out vec4 shvisColorVSOutput;
${tonemap}

vec3 shvisLightAt(int i)
{
  return vec3(shvisLight[3 * i], shvisLight[3 * i + 1], shvisLight[3 * i + 2]);
}

// sum_lm shvisZonal[l] Y_lm(d) L'_lm for a unit direction d: the real SH basis (with the
// Condon-Shortley phase) by the normalised associated Legendre recurrence, values O(1);
// c + i s = (x + i y)^m carries the azimuth and the sin^m(theta) factor.
vec3 shvisBentRadiance(vec3 d)
{
  vec3 sum = vec3(0.0);
  float pmm = 0.28209479177387814;  // P_00 = sqrt(1 / (4 pi))
  float c = 1.0;
  float s = 0.0;
  for (int m = 0; m <= ${lmax}; ++m)
  {
    float fm = float(m);
    if (m > 0)
    {
      pmm *= -sqrt((2.0 * fm + 1.0) / (2.0 * fm));
      float cn = c * d.x - s * d.y;
      s = c * d.y + s * d.x;
      c = cn;
    }
    float p2 = 0.0;
    float p1 = pmm;
    for (int l = m; l <= ${lmax}; ++l)
    {
      float p = pmm;
      if (l > m)
      {
        float fl = float(l);
        float a = sqrt((4.0 * fl * fl - 1.0) / (fl * fl - fm * fm));
        float b = sqrt(((fl - 1.0) * (fl - 1.0) - fm * fm) / (4.0 * (fl - 1.0) * (fl - 1.0) - 1.0));
        p = a * (d.z * p1 - b * p2);
        p2 = p1;
        p1 = p;
      }
      int centre = l * (l + 1);
      if (m == 0)
      {
        sum += shvisZonal[l] * p * shvisLightAt(centre);
      }
      else
      {
        sum += shvisZonal[l] * 1.4142135623730951 * p
          * (c * shvisLightAt(centre + m) + s * shvisLightAt(centre - m));
      }
    }
  }
  return sum;
}
