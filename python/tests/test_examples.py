"""The example scripts run end to end, as a user would run them (plots to a temp folder)."""

import importlib.util
import os
import pathlib
import subprocess
import sys

import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"
HAVE_MATPLOTLIB = importlib.util.find_spec("matplotlib") is not None
HAVE_PANDAS = importlib.util.find_spec("pandas") is not None


def run(script, tmp_path, *args):
    env = dict(os.environ, MPLBACKEND="Agg")
    out = subprocess.run(
        [sys.executable, str(EXAMPLES / script), *args],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300,
    )
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_modal_table_example(tmp_path):
    text = run("modal_table.py", tmp_path, "--band", "3", "10", "--out", "table.png")
    assert "certified = True" in text
    assert (tmp_path / "table.png").is_file() == HAVE_MATPLOTLIB
    if not HAVE_MATPLOTLIB:
        assert "no plot" in text


@pytest.mark.skipif(not HAVE_PANDAS, reason="the study example is about pandas")
def test_robot_mass_study_example(tmp_path):
    text = run("robot_mass_study.py", tmp_path)
    assert "shift of mode 4" in text and "robot_mass_kg" in text


def test_fit_example(tmp_path):
    text = run("fit_tension_ei.py", tmp_path, "--out", "fit.png")
    assert "RMS relative frequency error" in text
    assert (tmp_path / "fit.png").is_file() == HAVE_MATPLOTLIB
