"""``shvis.app``: the Qt workbench -- a PyVista plotter with SH panels around it.

State lives in :class:`shvis.app.model.SceneModel` (Qt-free, psygnal events); the main
view, the display and light toolbars (:mod:`~shvis.app.display_controls`) and every panel
observe it and write back only through it; :mod:`~shvis.app.jobs` runs bakes, references
and plans off the UI thread (the work itself lives in ``shvis.bake`` and ``shvis.accuracy``).
"""
