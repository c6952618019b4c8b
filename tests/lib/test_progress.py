"""The shared progress reporter: lines every 10 % or 10 s off a terminal, one final line with the time."""

from __future__ import annotations

import io
import re
import threading
import time

import pytest

from curvature._progress import Progress, progress, without_progress


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def _lines(buf):
    return buf.getvalue().splitlines()


def test_a_line_every_ten_percent_and_a_final_line_with_the_time():
    buf, clock = io.StringIO(), Clock()
    with Progress(25, "demo", stream=buf, clock=clock, interval=1e9) as p:
        for _ in range(25):
            clock.t += 2.0
            p.update()
    lines = _lines(buf)
    # 10 % of 25 is 2.5: lines at 3, 5, 8, 10, 13, 15, 18, 20, 23 done (never at 100 %: the final line says it)
    assert [int(re.match(r"demo: (\d+)/25 tasks \(\d+ %\), [\d.]+ s$", x).group(1)) for x in lines[:-1]] == [
        3, 5, 8, 10, 13, 15, 18, 20, 23]
    assert lines[1] == "demo: 5/25 tasks (20 %), 10.0 s"
    assert lines[-1] == "demo: 25 tasks in 50.0 s"


def test_ten_seconds_without_a_line_print_one_even_between_units():
    buf, clock = io.StringIO(), Clock()
    with Progress(1000, "slow", stream=buf, clock=clock, interval=0.05) as p:
        p.update()  # 0.1 %: no line
        assert _lines(buf) == []
        clock.t = 12.0  # one long unit: the heartbeat thread speaks
        deadline = time.monotonic() + 5
        while not _lines(buf) and time.monotonic() < deadline:
            time.sleep(0.01)
        assert _lines(buf) == ["slow: 1/1000 tasks (0 %), 12.0 s"]
    assert _lines(buf)[-1] == "slow: 1 task in 12.0 s"


def test_an_error_leaves_no_final_line_and_off_prints_nothing():
    buf = io.StringIO()
    with pytest.raises(KeyboardInterrupt):
        for i in progress(range(10), 10, "x", stream=buf):
            if i == 3:
                raise KeyboardInterrupt
    assert not any(" in " in x for x in _lines(buf))
    quiet = io.StringIO()
    assert list(progress(range(5), 5, "x", show=False, stream=quiet)) == list(range(5))
    assert quiet.getvalue() == ""
    assert not [t for t in threading.enumerate() if t.name == "progress"]


def test_a_terminal_gets_a_tqdm_bar():
    pytest.importorskip("tqdm")

    class Tty(io.StringIO):
        def isatty(self):
            return True

    buf = Tty()
    assert list(progress(range(3), 3, "bar", stream=buf)) == [0, 1, 2]
    out = buf.getvalue()
    assert "bar" in out and "3/3" in out and " in " not in out.splitlines()[-1]


def test_without_progress_drops_exactly_the_reporters_lines():
    buf, clock = io.StringIO(), Clock()
    with Progress(4, "a: b", stream=buf, clock=clock) as p:
        for _ in range(4):
            clock.t += 0.25
            p.update()
    text = "x: error: 3/4 tasks failed\n" + buf.getvalue() + "warning: one line\n"
    assert without_progress(text) == "x: error: 3/4 tasks failed\nwarning: one line\n"


def test_the_command_reports_its_steps_on_a_big_mesh_file(tmp_path, capsys, monkeypatch):
    import curvature
    from curvature import cli

    V, F = curvature.generate.icosphere(2)
    mesh = tmp_path / "m.obj"
    mesh.write_text("".join(f"v {a!r} {b!r} {c!r}\n" for a, b, c in V.tolist())
                    + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in F.tolist()))
    assert cli.main([str(mesh), "--out", str(tmp_path / "v.csv")]) == 0
    assert capsys.readouterr().err == ""  # a small file: no progress
    monkeypatch.setattr(cli, "BIG_MESH_BYTES", 0)
    assert cli.main([str(mesh), "--out", str(tmp_path / "v.csv")]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err[:2] == [f"curvature: {mesh}: 1/3 steps (33 %), " + err[0].rsplit(", ", 1)[1],
                       f"curvature: {mesh}: 2/3 steps (66 %), " + err[1].rsplit(", ", 1)[1]]
    assert re.fullmatch(rf"curvature: {re.escape(str(mesh))}: 3 steps in \d+\.\d s", err[-1]) and len(err) == 3
    assert without_progress("\n".join(err) + "\n") == ""
    # a failing step: the error is the last line, no final timing line
    bad = tmp_path / "bad.obj"
    bad.write_text("v 1 2\n")
    assert cli.main([str(bad)]) == 1
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith(f"curvature: error: {bad}")
