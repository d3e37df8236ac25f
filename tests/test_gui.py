"""The GUI path (sumo-gui through traci) on a virtual display, where Xvfb is installed."""

import os
import shutil
import subprocess
import time

import numpy as np
import pytest

from hvsumo.cli import main
from hvsumo.trace import read_trace

pytestmark = pytest.mark.sumo


@pytest.fixture
def display(monkeypatch):
    number = 90 + os.getpid() % 9
    server = subprocess.Popen(["Xvfb", f":{number}", "-screen", "0", "1280x1024x24"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(1.0)
    monkeypatch.setenv("DISPLAY", f":{number}")
    yield
    server.terminate()
    server.wait(timeout=10)


@pytest.mark.skipif(shutil.which("Xvfb") is None, reason="needs Xvfb (.ci/run installs it)")
def test_gui_run_drives_the_truck_like_libsumo(tmp_path, display):
    assert main(["run", "--gui", "--out", str(tmp_path / "gui"), "--no-progress"]) == 0
    assert main(["run", "--out", str(tmp_path / "lib"), "--no-progress"]) == 0
    gui, lib = (read_trace(tmp_path / d / "trace.parquet") for d in ("gui", "lib"))
    assert len(gui) == len(lib)
    assert np.allclose(gui.speed_kmh, lib.speed_kmh, atol=1e-6)


def test_gui_without_a_display_is_a_clear_error(tmp_path, monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    assert main(["run", "--gui", "--out", str(tmp_path)]) == 2
    assert "--gui needs a display" in capsys.readouterr().err
