// skybox_dec.glsl -- uniforms and the shared tonemap for VTK's skybox fragment shader.
// Replaces VTK::Output::Dec of vtkOpenGLSkybox's fragment shader (the tag is kept).
// Uniforms (set by shvis.render.skybox): float shvisExposure, int shvisOperator,
// float shvisGamma -- the same as the SH shader's, so the sky and the objects match.
//VTK::Output::Dec
uniform float shvisExposure;
uniform int shvisOperator;
uniform float shvisGamma;
${tonemap}
