// skybox_impl.glsl -- tonemaps the linear HDR texel instead of writing it as is.
// Replaces vtkOpenGLSkybox's final "gl_FragData[0] = color;" statement.
gl_FragData[0] = vec4(shvisTonemap(color.rgb, shvisExposure, shvisOperator, shvisGamma), 1.0);
