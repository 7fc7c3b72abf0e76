"""`reactc report`: one self-contained HTML page (no request can leave it), with the spec's
check, graph, partitions and a sim run; opened in a real headless Chromium (marked
`browser`), it renders something and logs nothing to the console."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

from reactc.cli import main

ROOT = Path(__file__).resolve().parents[2]
SPEC = ROOT / "examples" / "conveyor" / "conveyor.react"
NOMINAL = ROOT / "examples" / "conveyor" / "scenarios" / "nominal.toml"


def chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")


@pytest.fixture
def report(reactc):
    """`reactc report ARGS -o TMP/report.html`, run from the checkout: what it gave, and the page."""
    def run(tmp_path: Path, *args: str) -> tuple[subprocess.CompletedProcess, Path]:
        out = tmp_path / "report.html"
        return reactc("report", *args, "-o", str(out), cwd=ROOT), out
    return run


@pytest.fixture(scope="module")
def page(runtime_build: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("report") / "report.html"
    # what it prints goes to the setup's captured output
    assert main(["report", str(SPEC), "--scenario", str(NOMINAL), "-o", str(out)]) == 0
    return out


def test_page_holds_every_part(page: Path) -> None:
    text = page.read_text()
    for part in ("Run in the simulator", "What happened", "Check", "Task graph", "Partitions", "Spec"):
        assert f"<h2>{part}</h2>" in text
    # the trace plot and the last task with the world's truth, as inline PNGs
    assert text.count('src="data:image/png;base64,') == 2
    assert "The last task up close" in text
    assert "grasped, no impact, 2938 periods" in text
    assert "checks clean (3 tasks)" in text
    assert text.count("<svg") >= 2  # the graph and the partition map, inline
    assert "controller conveyor_grasp" in text  # the listing


def test_page_is_self_contained(page: Path) -> None:
    text = page.read_text()
    assert "Content-Security-Policy" in text and "default-src 'none'" in text
    assert not re.search(r"""(?:src|href)\s*=\s*["'](?:https?:|//|file:)""", text, re.I)
    assert not re.search(r"@import|url\(\s*['\"]?https?:", text, re.I)
    assert "<script" not in text


def test_spec_text_is_escaped(runtime_build: Path, tmp_path: Path, report) -> None:
    spec = tmp_path / "evil.react"
    spec.write_text(SPEC.read_text().replace('"object too large"', '"</pre><script>alert(1)</script>"'))
    done, out = report(tmp_path, str(spec), "--scenario", str(NOMINAL))
    assert done.returncode == 0, done.stderr
    text = out.read_text()
    assert "<script" not in text and "&lt;/pre&gt;&lt;script&gt;" in text


def test_spec_with_errors_gets_a_page_and_exit_1(tmp_path: Path, report) -> None:
    done, out = report(tmp_path, str(ROOT / "tests" / "diagnostics" / "partition_gap_boundary.react"))
    assert done.returncode == 1
    text = out.read_text()
    assert "the spec has errors" in text and "does not cover every reading" in text
    assert "Run in the simulator" not in text and "<h2>Partitions</h2>" in text


def test_bad_scenario_is_a_usage_error(runtime_build: Path, tmp_path: Path, report) -> None:
    done, out = report(tmp_path, str(SPEC), "--scenario", str(tmp_path / "none.toml"))
    assert done.returncode == 2 and "the run failed" in done.stderr and "none.toml" in done.stderr
    assert not out.exists()


def open_in_browser(html: Path, shot: Path) -> str:
    done = subprocess.run([chromium(), "--headless=new", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                           "--window-size=1200,1600", f"--screenshot={shot}", "--enable-logging=stderr", "--v=0",
                           html.as_uri()], capture_output=True, text=True, timeout=120)
    assert shot.is_file(), done.stderr
    return done.stderr


def console(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if ":CONSOLE" in line]


@pytest.mark.browser
@pytest.mark.skipif(chromium() is None, reason="no Chromium (make test installs it where it may)")
def test_in_a_headless_browser(page: Path, tmp_path: Path) -> None:
    import matplotlib.image as mpimg

    # the console check can fail: a page with an error in it is caught
    bad = tmp_path / "bad.html"
    bad.write_text("<!DOCTYPE html><html><body><p>x</p><script>undefinedFn()</script></body></html>")
    assert any("undefinedFn" in line for line in console(open_in_browser(bad, tmp_path / "bad.png")))

    stderr = open_in_browser(page, tmp_path / "shot.png")
    assert console(stderr) == [], console(stderr)
    pixels = mpimg.imread(tmp_path / "shot.png")
    assert pixels.shape[:2] == (1600, 1200)
    gray = pixels[..., :3].mean(axis=2)
    assert gray.std() > 0.05  # not blank: text, tables and the graph
    assert (gray < 0.5).mean() > 0.005  # some dark ink on the page
