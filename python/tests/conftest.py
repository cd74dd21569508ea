import os
import subprocess

import pytest


@pytest.fixture(scope="session")
def motionkit_binary():
    path = os.environ.get("MOTIONKIT_BINARY")
    if not path or not os.path.exists(path):
        pytest.skip("MOTIONKIT_BINARY not set (run through ctest): the command-line comparisons need it")
    return path


@pytest.fixture(scope="session")
def cli(motionkit_binary):
    def run(*args):
        r = subprocess.run([motionkit_binary, *map(str, args)], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        return r
    return run


@pytest.fixture(scope="session")
def datasets():
    path = os.environ.get("MOTIONKIT_SHARED_DATASETS", "")
    if not os.path.isdir(path):
        pytest.skip(f"shared datasets not found at '{path}'")
    return path
