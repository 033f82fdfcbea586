"""examples/python/regions_demo.py runs and writes its picture."""

import os
import subprocess
import sys

import pytest

from conftest import SOURCE_DIR


def test_regions_demo_writes_a_png(tmp_path):
    pytest.importorskip("matplotlib")
    out = tmp_path / "demo.png"
    env = dict(os.environ, MPLBACKEND="Agg")
    completed = subprocess.run([sys.executable, str(SOURCE_DIR / "examples" / "python" / "regions_demo.py"), str(out)],
                               capture_output=True, text=True, env=env, timeout=300)
    assert completed.returncode == 0, completed.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000
