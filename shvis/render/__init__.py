"""``shvis.render``: VTK/OpenGL -- SH actors, shader replacements, lobes, screenshots.

The only layer below the GUI that touches OpenGL; GLSL sources live in ``shaders/``. An SH
mesh is :func:`~shvis.render.sh_actor.add_sh_mesh`: what the GL context can hold
(:mod:`~shvis.render.gpu_budget`), its shader program (:mod:`~shvis.render.program`), its
per-mesh state and uniforms (:mod:`~shvis.render.mesh_controller`) and the CPU reference
actor (:mod:`~shvis.render.cpu_actor`). VTK classes come from :mod:`shvis.render._vtk`.
"""
