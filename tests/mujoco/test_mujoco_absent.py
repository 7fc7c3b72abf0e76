"""The mujoco backend's plumbing that needs no MuJoCo: where the extra is looked for, and a
controller built without it, which names the extra when --backend mujoco is asked."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from reactc.resources import mujoco_paths

from test_mujoco import CELL, CONVEYOR, build, run

ROOT = Path(__file__).resolve().parents[2]


def test_resources_prints_the_include_and_lib_dirs() -> None:
    done = subprocess.run([sys.executable, "-m", "reactc.resources", "mujoco"], capture_output=True,
                          text=True, cwd=ROOT)
    assert done.returncode == 0
    found = mujoco_paths()
    assert done.stdout == ("" if found is None else f"{found[0]}\n{found[1]}\n")
    if found is not None:
        assert (found[0] / "mujoco" / "mujoco.h").is_file()
        assert list(found[1].glob("libmujoco.so*"))


def test_built_without_the_backend_names_the_extra(runtime_build: Path, tmp_path: Path) -> None:
    out = build(CONVEYOR / "conveyor.react", tmp_path / "plain", "MUJOCO_INC=", "MUJOCO_LIB=")
    done = run(out / "conveyor_grasp", "--model", str(CELL))
    assert done.returncode == 2
    assert "unknown backend 'mujoco'" in done.stderr
    assert "pip install 'reactc[mujoco]'" in done.stderr and "rebuild" in done.stderr


def test_sweep_backend_and_model_go_together(tmp_path: Path, capsys) -> None:
    """Checked before anything is built or run, so with or without the extra."""
    from reactc.cli import main

    spec = str(CONVEYOR / "conveyor.react")
    for args, message in ((["--model", str(CELL)], "--model is the mujoco backend's MJCF model; it needs "
                                                   "--backend mujoco"),
                          (["--backend", "mujoco"], "--backend mujoco needs --model F.xml"),
                          (["--backend", "mujoco", "--model", str(tmp_path / "none.xml")], "cannot read")):
        for extra in (["-o", str(tmp_path / "o")], ["--list-keys"]):
            if extra == ["--list-keys"] and "none.xml" in args[-1]:
                continue  # --list-keys asks the binary, which says it cannot read the model
            assert main(["sweep", spec, *args, *extra]) == 2
            assert message in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
