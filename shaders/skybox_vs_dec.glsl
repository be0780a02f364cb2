// skybox_vs_dec.glsl -- the direction output of the skybox vertex shader.
// Replaces VTK::PositionVC::Dec of VTK's polydata vertex shader (the tag is kept).
//VTK::PositionVC::Dec
out vec3 shvisDirWC;
