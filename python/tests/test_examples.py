"""examples/python runs as a user would run it."""

import os
import pathlib
import subprocess
import sys

import pytest


def test_analyse_study_example(tmp_path, motionkit_binary):
    script = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python" / "analyse_study.py"
    env = dict(os.environ, MOTIONKIT_BINARY=motionkit_binary)
    r = subprocess.run([sys.executable, str(script), str(tmp_path)], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    assert "peak speed" in r.stdout and "movements" in r.stdout


def test_analyse_study_notebook(tmp_path, motionkit_binary, monkeypatch):
    """examples/python/analyse_study.ipynb, executed offline with Debian's nbclient and ipykernel."""
    nbformat = pytest.importorskip("nbformat", reason="python3-nbformat is not installed")
    nbclient = pytest.importorskip("nbclient", reason="python3-nbclient is not installed")
    pytest.importorskip("ipykernel", reason="python3-ipykernel is not installed")
    path = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python" / "analyse_study.ipynb"
    notebook = nbformat.read(path, as_version=4)
    # The kernel inherits the environment (and PYTHONPATH).
    monkeypatch.setenv("PYDEVD_DISABLE_FILE_VALIDATION", "1")
    monkeypatch.setenv("MOTIONKIT_BINARY", motionkit_binary)
    monkeypatch.setenv("MOTIONKIT_NOTEBOOK_OUT", str(tmp_path))
    nbclient.NotebookClient(notebook, timeout=300, kernel_name="python3").execute()
    outputs = "".join(o.get("text", "") + str(o.get("data", {}).get("text/plain", ""))
                      for c in notebook.cells if c.cell_type == "code" for o in c.outputs)
    assert "peak speed" in outputs and "throughput" in outputs
    assert (tmp_path / "pointing.csv").exists()
