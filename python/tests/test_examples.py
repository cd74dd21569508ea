"""examples/python runs as a user would run it."""

import os
import pathlib
import subprocess
import sys


def test_analyse_study_example(tmp_path, motionkit_binary):
    script = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python" / "analyse_study.py"
    env = dict(os.environ, MOTIONKIT_BINARY=motionkit_binary)
    r = subprocess.run([sys.executable, str(script), str(tmp_path)], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    assert "peak speed" in r.stdout and "movements" in r.stdout
