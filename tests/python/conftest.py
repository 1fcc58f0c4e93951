"""Fixtures of the Python module's tests (test_module.py, test_data.py), run by ctest as
python_module: the CLI (DEMEA_CLI), the bundle under test (DEMEA_TEST_BUNDLE) and a small hand
dataset that the CLI generates once per run."""
import os
import subprocess

import pytest


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("DEMEA_CLI")
    assert path and os.path.isfile(path), "DEMEA_CLI must name the built demea program (ctest sets it)"
    return path


@pytest.fixture(scope="session")
def bundle():
    path = os.environ.get("DEMEA_TEST_BUNDLE")
    assert path and os.path.isfile(path), "DEMEA_TEST_BUNDLE must name a .demea bundle (ctest sets it)"
    return path


@pytest.fixture(scope="session")
def run_cli(cli):
    def run(*args):
        return subprocess.run([cli, *map(str, args)], check=True, capture_output=True, text=True).stdout
    return run


@pytest.fixture(scope="session")
def hand_data(run_cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("data") / "hand40"
    run_cli("data", "hand", "--count", 40, "--seed", 1, "--out", out)
    return out


def read_obj_vertices(path):
    """The 'v' lines of an OBJ file, in file order, as (N, 3) floats."""
    import numpy as np
    with open(path) as f:
        return np.array([[float(x) for x in line.split()[1:4]] for line in f if line.startswith("v ")])
