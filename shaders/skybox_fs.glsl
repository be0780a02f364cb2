// skybox_fs.glsl -- the whole fragment shader of the skybox: looks up the lat-long HDR
// texture in the direction of the pixel and tonemaps it like the SH objects.
//
// Set with SetFragmentShaderCode on a full-screen quad (see skybox_vs_impl.glsl); VTK
// fills its System and Output tags. Lat-long convention of shvis.lighting.frames:
// theta from the image's +Y, u = atan(x, -z) / 2 pi; texture rows run bottom-up.
// Uniforms (custom fragment uniforms, declared here):
//   sampler2D actortexture       the lat-long map (VTK's name for an actor's texture)
//   vec3 shvisSkyX, shvisSkyY, shvisSkyZ   the image axes in the world (columns of R)
//   float shvisExposure, float shvisGamma, sampler2D shvisResponseTex   see tonemap.glsl
// Constants: ${tone_variant} declares shvisOperator, shvisPowerGamma and shvisResponse
// (shvis.render.variant.ToneVariant).
//VTK::System::Dec
//VTK::Output::Dec
in vec3 shvisDirWC;
uniform sampler2D actortexture;
uniform vec3 shvisSkyX;
uniform vec3 shvisSkyY;
uniform vec3 shvisSkyZ;
uniform float shvisExposure;
uniform float shvisGamma;
uniform sampler2D shvisResponseTex;
${tone_variant}
${tonemap}
void main()
{
  vec3 d = normalize(shvisDirWC);
  vec3 img = vec3(dot(d, shvisSkyX), dot(d, shvisSkyY), dot(d, shvisSkyZ));
  float theta = acos(clamp(img.y, -1.0, 1.0));
  float u = atan(img.x, -img.z) / 6.283185307179586;
  u = u < 0.0 ? u + 1.0 : u;
  vec3 radiance = textureLod(actortexture, vec2(u, 1.0 - theta / 3.141592653589793), 0.0).rgb;
  gl_FragData[0] = vec4(shvisTonemap(radiance, shvisExposure, shvisOperator, shvisPowerGamma,
                                     shvisGamma, shvisResponse, shvisResponseTex), 1.0);
}
