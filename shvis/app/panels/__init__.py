"""Dockable panels: each is a live view of :class:`shvis.app.model.SceneModel`."""
