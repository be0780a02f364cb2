// tonemap.glsl -- linear HDR radiance to display values, shared by the SH object shader
// and the skybox. Same formulas as shvis/lighting/tonemap.py (tested against it).
//
// Inserted as a library (no VTK:: tag of its own) by shvis.render.shaders.
// Uniforms (declared by the including shader through VTK's custom uniforms):
//   float u_exposure   exposure in stops (x * 2^stops)
//   int   u_operator   0 linear (clamp), 1 Reinhard x/(1+x), 2 filmic (Narkowicz ACES fit)
//   float u_gamma      <= 0: sRGB encoding; > 0: power law x^(1/gamma)

vec3 shvisToneCurve(vec3 x, int op)
{
  x = max(x, vec3(0.0));
  if (op == 1) { return x / (vec3(1.0) + x); }
  if (op == 2) {
    return clamp(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
  }
  return clamp(x, 0.0, 1.0);
}

vec3 shvisEncode(vec3 y, float gammaValue)
{
  y = clamp(y, 0.0, 1.0);
  if (gammaValue > 0.0) { return pow(y, vec3(1.0 / gammaValue)); }
  vec3 lo = 12.92 * y;
  vec3 hi = 1.055 * pow(y, vec3(1.0 / 2.4)) - 0.055;
  return mix(hi, lo, vec3(lessThanEqual(y, vec3(0.0031308))));
}

vec3 shvisTonemap(vec3 radiance, float exposureStops, int op, float gammaValue)
{
  return shvisEncode(shvisToneCurve(radiance * exp2(exposureStops), op), gammaValue);
}
