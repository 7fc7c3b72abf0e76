"""`reactc run` says what was probably meant when a flag does not go with the backend,
instead of failing later at a channel binding or ignoring the flag."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SPEC = str(ROOT / "examples" / "conveyor" / "conveyor.react")
NOMINAL = str(ROOT / "examples" / "conveyor" / "scenarios" / "nominal.toml")


@pytest.mark.parametrize("args,message", [
    (["--input", "t.csv"], "--input t.csv is a trace to replay, which the sim backend does not read; "
                           "did you mean --backend replay?"),
    (["--backend", "replay", "--input", "t.csv", "--scenario", NOMINAL],
     f"--scenario {NOMINAL} sets up the sim's world, which the replay backend does not have; replay reads --input F.csv "
     "(did you mean --backend sim?)"),
    (["--backend", "replay"], "--backend replay needs --input F.csv, a trace to replay (or - for stdin)"),
])
def test_flags_that_do_not_go_with_the_backend(args: list[str], message: str, tmp_path: Path, reactc) -> None:
    done = reactc("run", SPEC, *args, cwd=tmp_path)
    assert done.returncode == 2
    assert done.stderr == f"reactc: error: {message}\n"
