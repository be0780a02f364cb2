// sh_reflect_dec.glsl -- the environment of mirror parts, looked up along reflected rays.
//
// Pasted into sh_vertex_dec.glsl (its ${reflect_dec}) when some part has a specular layer.
// Uniforms: sampler2D shvisEnvTex (the lat-long map as a linear float texture, rows
// bottom-up, repeat in u); vec3 shvisEnvX, shvisEnvY, shvisEnvZ: the rows of O^T R_obj,
// which take an object-frame direction to the map's own frame (O: the environment's
// orientation). Lat-long convention of shvis.lighting.frames, as in skybox_fs.glsl.
uniform sampler2D shvisEnvTex;
vec3 shvisEnvRadiance(vec3 dirMC)
{
  vec3 img = vec3(dot(shvisEnvX, dirMC), dot(shvisEnvY, dirMC), dot(shvisEnvZ, dirMC));
  float theta = acos(clamp(img.y, -1.0, 1.0));
  float u = atan(img.x, -img.z) / 6.283185307179586;
  u = u < 0.0 ? u + 1.0 : u;
  return textureLod(shvisEnvTex, vec2(u, 1.0 - theta / 3.141592653589793), 0.0).rgb;
}
