"""Shared fixtures: small generated networks (a few hundred vertices, so the suite stays fast)
and the erythro program, for comparing with its JSON."""
import os
import pathlib
import shutil

import pytest

import erythro

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def biconcave():
    """A 500-vertex network on the biconcave Eq. 14 surface (the studies' construction)."""
    return erythro.make_network(level=3, vertices=500, seed=1, shape="biconcave")


@pytest.fixture(scope="session")
def biconcave_file(biconcave, tmp_path_factory):
    path = tmp_path_factory.mktemp("meshes") / "biconcave500.ply"
    biconcave.write(str(path))
    return path


@pytest.fixture(scope="session")
def program():
    """The erythro program of the same build, or None."""
    candidates = [os.environ.get("ERYTHRO_BINARY"), str(ROOT / "build" / "erythro"),
                  shutil.which("erythro")]
    for c in candidates:
        if c and os.access(c, os.X_OK):
            return c
    return None
