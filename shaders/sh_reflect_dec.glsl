// sh_reflect_dec.glsl -- the environment of mirror parts, looked up along reflected rays.
//
// Pasted into sh_vertex_dec.glsl (its ${reflect_dec}) when some part has a specular layer.
// Uniforms: sampler2D shvisEnvTex (the lat-long map as a linear float texture, rows
// bottom-up, repeat in u); vec3 shvisEnvX, shvisEnvY, shvisEnvZ: the rows of O^T R_obj,
// which take an object-frame direction to the map's own frame (O: the environment's
// orientation). Lat-long convention of shvis.lighting.frames, as in skybox_fs.glsl.
// sampler2D shvisNeighbourTex: what the object sees of its neighbours and the lamp
// (shvis.bake.neighbours.neighbour_view), a world-frame lat-long map of premultiplied RGBA;
// vec3 shvisWorldX, shvisWorldY, shvisWorldZ: the rows of R_obj (object -> world).
uniform sampler2D shvisEnvTex;
uniform sampler2D shvisNeighbourTex;
vec2 shvisLatlongUV(vec3 d)
{
  float theta = acos(clamp(d.y, -1.0, 1.0));
  float u = atan(d.x, -d.z) / 6.283185307179586;
  u = u < 0.0 ? u + 1.0 : u;
  return vec2(u, 1.0 - theta / 3.141592653589793);
}
vec3 shvisEnvRadiance(vec3 dirMC)
{
  vec3 img = vec3(dot(shvisEnvX, dirMC), dot(shvisEnvY, dirMC), dot(shvisEnvZ, dirMC));
  vec3 world = vec3(dot(shvisWorldX, dirMC), dot(shvisWorldY, dirMC), dot(shvisWorldZ, dirMC));
  vec4 near = textureLod(shvisNeighbourTex, shvisLatlongUV(world), 0.0);
  return textureLod(shvisEnvTex, shvisLatlongUV(img), 0.0).rgb * (1.0 - near.a) + near.rgb;
}
