"""python -m fahp reproduce: the notebook scheduler, with the kernel replaced by a fake (real execution: nbmake, .ci/run)."""

import pytest

from fahp import reproduce


def _fake_notebooks(tmp_path, monkeypatch, fail=()):
    """Seven empty notebooks in tmp_path and an _execute that records the order they start in."""
    import threading
    import time

    from fahp import cli, reproduce

    names = ["01-a", "02-b", "03-c", "07-comparison", "08-benchmark", "09-speed", "10-x"]
    for n in names:
        (tmp_path / f"{n}.ipynb").write_text("{}")
    started, lock = [], threading.Lock()

    def fake(path, timeout, clients=None):
        with lock:
            started.append(path.name[:2])
        if path.name[:2] in fail:  # at once, while the others are still running
            raise reproduce.NotebookError(f"{path.name}: cell 3 failed: ZeroDivisionError")
        time.sleep(0.2)

    monkeypatch.setattr(cli.paths, "NOTEBOOKS", tmp_path)
    monkeypatch.setattr(cli.paths, "RESULTS", tmp_path / "results")
    monkeypatch.setattr(cli.paths, "FIGURES", tmp_path / "figures")
    monkeypatch.setattr(reproduce, "execute_notebook", fake)
    return cli, started


@pytest.mark.parametrize("jobs", [2, 3])
def test_reproduce_runs_every_notebook_once_longest_first(tmp_path, monkeypatch, capsys, jobs):
    cli, started = _fake_notebooks(tmp_path, monkeypatch)
    assert cli.main(["reproduce", "--jobs", str(jobs)]) == 0
    assert sorted(started) == ["01", "02", "03", "07", "08", "09", "10"]
    assert set(started[:2]) == {"07", "08"}  # submitted first; their threads may start in either order
    out = capsys.readouterr().out
    assert f"running 7 notebooks, {jobs} at a time" in out
    assert [line.split("]")[0] for line in out.splitlines() if line.startswith("[")] == [f"[{k}/7" for k in range(1, 8)]


def test_reproduce_serial_keeps_the_numbered_order(tmp_path, monkeypatch, capsys):
    cli, started = _fake_notebooks(tmp_path, monkeypatch)
    assert cli.main(["reproduce", "--jobs", "1", "--only", "09", "01", "08"]) == 0
    assert started == ["01", "08", "09"]
    assert "[2/3] 08-benchmark.ipynb ... ok (" in capsys.readouterr().out


@pytest.mark.parametrize("jobs", [1, 2])
def test_reproduce_failure_is_one_line_and_starts_nothing_more(tmp_path, monkeypatch, capsys, jobs):
    cli, started = _fake_notebooks(tmp_path, monkeypatch, fail=("08",))
    assert cli.main(["reproduce", "--jobs", str(jobs)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["error: 08-benchmark.ipynb: cell 3 failed: ZeroDivisionError"]
    # Serially 08 comes after 01-07 and stops the run; in parallel it starts at once, beside 07, and
    # nothing more is started once it has failed (07, still running, finishes).
    if jobs == 1:
        assert started == ["01", "02", "03", "07", "08"]
    else:
        assert sorted(started) == ["07", "08"]


@pytest.mark.parametrize("jobs", ["0", "-3"])
def test_reproduce_refuses_a_bad_job_count(tmp_path, monkeypatch, capsys, jobs):
    cli, started = _fake_notebooks(tmp_path, monkeypatch)
    assert cli.main(["reproduce", "--jobs", jobs]) == 2
    assert capsys.readouterr().err.strip() == f"error: --jobs must be >= 1, got {jobs}"
    assert started == []


def test_longest_first_moves_only_the_long_notebooks():
    from pathlib import Path

    from fahp import reproduce

    nbs = [Path(f"{n}.ipynb") for n in ("01-a", "02-b", "07-c", "08-d", "09-e")]
    assert [p.name[:2] for p in reproduce._longest_first(nbs)] == ["07", "08", "01", "02", "09"]
    assert [p.name[:2] for p in reproduce._longest_first(nbs[:2])] == ["01", "02"]


def test_reproduce_interrupted_kills_the_running_kernels_and_starts_nothing(tmp_path, monkeypatch, capsys):
    import concurrent.futures
    import threading
    import time
    from types import SimpleNamespace

    cli, started = _fake_notebooks(tmp_path, monkeypatch)
    killed, registered, released = [], [], threading.Event()

    class Kernel:  # what _kill_kernels reaches: client.km.provisioner.process.kill()
        def __init__(self, name):
            self.name = name

        def kill(self):
            killed.append(self.name)
            released.set()

    def fake(path, timeout, clients=None):
        started.append(path.name[:2])
        clients.append(SimpleNamespace(km=SimpleNamespace(provisioner=SimpleNamespace(process=Kernel(path.name[:2])))))
        registered.append(path.name[:2])
        released.wait(10)  # a kernel running until it is killed
        raise reproduce.NotebookError(f"{path.name}: DeadKernelError: Kernel died")

    def ctrl_c(*args, **kwargs):  # the user presses Ctrl-C while the main thread waits
        while len(registered) < 2:
            time.sleep(0.01)
        raise KeyboardInterrupt

    monkeypatch.setattr(reproduce, "execute_notebook", fake)
    monkeypatch.setattr(concurrent.futures, "wait", ctrl_c)
    assert cli.main(["reproduce", "--jobs", "2"]) == 130
    assert sorted(killed) == ["07", "08"] and sorted(started) == ["07", "08"]
    assert capsys.readouterr().err.strip() == "interrupted"


def test_reproduce_reports_any_notebook_error_as_one_line(tmp_path, monkeypatch, capsys):
    cli, started = _fake_notebooks(tmp_path, monkeypatch)

    def fake(path, timeout, clients=None):
        started.append(path.name[:2])
        if path.name.startswith("08"):
            raise RuntimeError("boom")

    monkeypatch.setattr(reproduce, "execute_notebook", fake)
    assert cli.main(["reproduce", "--jobs", "2"]) == 2
    captured = capsys.readouterr()
    assert captured.err.strip().splitlines() == ["error: 08-benchmark.ipynb: RuntimeError('boom')"]
    assert "08-benchmark.ipynb FAILED" in captured.out


def test_reproduce_without_notebooks_runs_nothing(tmp_path, monkeypatch, capsys):
    from fahp import cli

    monkeypatch.setattr(cli.paths, "NOTEBOOKS", tmp_path)
    monkeypatch.setattr(cli.paths, "RESULTS", tmp_path / "results")
    monkeypatch.setattr(cli.paths, "FIGURES", tmp_path / "figures")
    for jobs in ([], ["--jobs", "4"]):
        assert cli.main(["reproduce", *jobs]) == 0
        assert "Paper vs reproduced:" in capsys.readouterr().out
