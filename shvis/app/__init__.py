"""``shvis.app``: the Qt workbench -- a PyVista plotter with SH panels around it.

State lives in :class:`shvis.app.model.SceneModel` (Qt-free, psygnal events); the main
view and every panel observe it and write back only through it.
"""
