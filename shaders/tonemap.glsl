// tonemap.glsl -- linear HDR radiance to display values, shared by the SH object shader
// and the skybox. Same formulas as shvis/lighting/tonemap.py (tested against it).
//
// Inserted as a library (no VTK:: tag of its own) by shvis.render.shaders, which fills
// the LUT constants from shvis.lighting.tonemap. Arguments: exposureStops and gammaValue
// are uniforms of the includer; op, powerGamma and response are its compile-time
// constants (shvis.render.variant), so the branches on them fold away:
//   exposureStops  exposure in stops (x * 2^stops)
//   op             0 linear (clamp), 1 Reinhard x/(1+x), 2 filmic (Narkowicz ACES fit)
//   powerGamma     false: sRGB encoding; true: power law x^(1/gammaValue)
//   response       true: the camera response LUT replaces operator and encoding
//   lut            ${lut_size} x 1 float RGB texture: entry i holds the curve's display
//                  value at log2 x = ${lut_lo} + i (${lut_hi} - ${lut_lo}) / (${lut_size} - 1)

vec3 shvisToneCurve(vec3 x, int op)
{
  x = max(x, vec3(0.0));
  if (op == 1) { return x / (vec3(1.0) + x); }
  if (op == 2) {
    return clamp(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
  }
  return clamp(x, 0.0, 1.0);
}

vec3 shvisEncode(vec3 y, bool powerGamma, float gammaValue)
{
  y = clamp(y, 0.0, 1.0);
  if (powerGamma) { return pow(y, vec3(1.0 / gammaValue)); }
  vec3 lo = 12.92 * y;
  vec3 hi = 1.055 * pow(y, vec3(1.0 / 2.4)) - 0.055;
  return mix(hi, lo, vec3(lessThanEqual(y, vec3(0.0031308))));
}

float shvisLutChannel(sampler2D lut, float t, int channel)
{
  int i0 = int(floor(t));
  int i1 = min(i0 + 1, ${lut_size} - 1);
  float v0 = texelFetch(lut, ivec2(i0, 0), 0)[channel];
  float v1 = texelFetch(lut, ivec2(i1, 0), 0)[channel];
  return mix(v0, v1, t - float(i0));
}

vec3 shvisResponseCurve(vec3 x, sampler2D lut)
{
  vec3 t = (log2(max(x, vec3(1e-30))) - ${lut_lo}) / (${lut_hi} - ${lut_lo});
  t = clamp(t, 0.0, 1.0) * float(${lut_size} - 1);
  return vec3(shvisLutChannel(lut, t.r, 0), shvisLutChannel(lut, t.g, 1),
              shvisLutChannel(lut, t.b, 2));
}

vec3 shvisTonemap(vec3 radiance, float exposureStops, int op, bool powerGamma,
                  float gammaValue, bool response, sampler2D lut)
{
  vec3 x = radiance * exp2(exposureStops);
  if (response) { return shvisResponseCurve(x, lut); }
  return shvisEncode(shvisToneCurve(x, op), powerGamma, gammaValue);
}

// Signed values (band and coefficient views): luminance x 2^stops in [-1, 1] to a
// blue - grey - red display colour; the same stops as shvis.lighting.tonemap.diverging.
vec3 shvisDiverging(vec3 value, float exposureStops)
{
  float v = clamp(dot(value, vec3(0.2126, 0.7152, 0.0722)) * exp2(exposureStops), -1.0, 1.0);
  vec3 mid = vec3(0.865, 0.865, 0.865);
  vec3 end = v < 0.0 ? vec3(0.230, 0.299, 0.754) : vec3(0.706, 0.016, 0.150);
  return mid + (end - mid) * abs(v);
}
