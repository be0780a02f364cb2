"""Suite-wide ordering: the Qt workbench tests run last.

Mesa cannot render offscreen through EGL in a process that already has Qt's GLX
contexts (every EGL frame comes back black), while GLX after EGL works. So the tests
under ``tests/app`` are moved behind all the others.
"""


def pytest_collection_modifyitems(session, config, items):
    items.sort(key=lambda item: "tests/app/" in item.nodeid.replace("\\", "/"))
