"""``shvis.web``: the workbench in a browser -- ``shvis serve``, a trame app.

The scene is the Qt workbench's own: a :class:`shvis.app.model.SceneModel` observed by a
:class:`shvis.app.view.SceneView` that draws into an offscreen (EGL) plotter; trame's
remote view streams that render window's pictures to the page, whose controls write back
through the model (:mod:`~shvis.web.controls`). No Qt is imported here.
"""
