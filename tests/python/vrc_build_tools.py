"""Shared pieces of the independent-reader tests (a plain module: a second
conftest.py would collide with bindings/python/tests/conftest.py)."""
import os

import pytest


def build_tool(name, env_var):
    """The path of a helper program the meson build made (tests/NAME): from
    `env_var`, else from VRC_BUILD_DIR; skips the test when neither has it."""
    path = os.environ.get(env_var)
    if not path and os.environ.get("VRC_BUILD_DIR"):
        path = os.path.join(os.environ["VRC_BUILD_DIR"], "tests", name)
    if not path or not os.access(path, os.X_OK):
        pytest.skip(f"{name} not found: set {env_var} (or VRC_BUILD_DIR) to the meson build")
    return path
