"""``shvis.render``: VTK/OpenGL -- SH actors, shader replacements, lobes, screenshots.

The only layer below the GUI that touches OpenGL; GLSL sources live in ``shaders/``.
"""
