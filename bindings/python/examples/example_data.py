"""Where the examples find ../shared/data, from any working directory.

find(name): $VRC_DATA_DIR/name when VRC_DATA_DIR is set; else the first
shared/data/name (or data/name) in this folder or one of its parents;
else None, and the example says what to pass."""

import os

HERE = os.path.dirname(os.path.abspath(__file__))


def find(name):
    env = os.environ.get("VRC_DATA_DIR")
    if env:
        path = os.path.join(env, name)
        return path if os.path.exists(path) else None
    folder = HERE
    while True:
        for sub in (("shared", "data"), ("data",)):
            path = os.path.join(folder, *sub, name)
            if os.path.exists(path):
                return path
        parent = os.path.dirname(folder)
        if parent == folder:
            return None
        folder = parent
