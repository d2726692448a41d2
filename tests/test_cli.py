"""The command line, run as ``python -m fahp`` in a subprocess."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import fahp
import fahp.paths
from fahp.execute import execute
from fahp.planner import make_planner, navigate

ROOT = Path(__file__).resolve().parents[1]
FACTORY = str(fahp.paths.WORLDS / "factory.json")


def _cli(*args):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, (str(ROOT), os.environ.get("PYTHONPATH"))))}
    return subprocess.run([sys.executable, "-m", "fahp", *args], capture_output=True, text=True, env=env, timeout=120)


def test_cli_navigate_writes_the_result(tmp_path):
    out = tmp_path / "r.json"
    r = _cli("navigate", FACTORY, "--planner", "fahp", "--preference", "safety", "--out", str(out))  # the model's defaults
    assert r.returncode == 0, r.stderr
    res = json.loads(out.read_text())
    assert {"status", "path", "distance", "safety_score", "steep_turns", "min_clearance", "decisions"} <= set(res)
    assert res["status"] == "reached" and len(res["path"][0]) == 3
    committed = json.loads((fahp.paths.RESULTS / "navigation_fahp_safety.json").read_text())
    assert res["path"] == committed["path"]


def test_cli_weights():
    r = _cli("weights", "--rm", "1 4 6; 0.25 1 2; 0.1667 0.5 1")
    assert r.returncode == 0
    assert "AHP (Eqs. 2-3) weights: 0.6999 0.1935 0.1066" in r.stdout and "CR = 0.00" in r.stdout


@pytest.mark.parametrize("content, message", [
    ('{"name": "x", "bounds": [0, 0, 10, 10], ', "invalid JSON"),
    ('{"name": "x", "obstacles": [], "start": [1, 1, 0], "goal": [9, 9]}', "bounds"),
    ('{"name": "x", "bounds": [0, 0, 10, 10], "obstacles": [{"rect": [4, 4, 2, 2]}], "start": [5, 5, 0], "goal": [9, 9]}', "inside obstacle"),
    ('{"name": "x", "bounds": [0, 0, 10, 10], "obstacles": [], "start": [1, 1, 0], "goal": [19, 9]}', "outside"),
    ('{"name": "x", "bounds": [0, 0, 10, 10], "obstacles": [{"rect": [4, 4, -2, 2]}], "start": [1, 1, 0], "goal": [9, 9]}', "width"),
])
def test_cli_bad_world_is_one_line(tmp_path, content, message):
    p = tmp_path / "w.json"
    p.write_text(content)
    r = _cli("navigate", str(p))
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    assert message in r.stderr


@pytest.mark.parametrize("args, message", [
    (["weights", "--rm", "1 4; 1 1"], "not reciprocal"),
    (["weights", "--rm", "1 x; 1 1"], "not a number"),
    (["weights", "--rm", "1 2 3; 1 1"], "different lengths"),
    (["weights", "--rm", "1 2; 0.5 1", "--d", "-1"], "--d must be a finite number > 0"),
])
def test_cli_bad_matrix_is_one_line(args, message):
    r = _cli(*args)
    assert r.returncode == 2 and message in r.stderr and "Traceback" not in r.stderr


def test_cli_bad_rm_for_navigate(tmp_path):
    r = _cli("navigate", FACTORY, "--rm", "1 4 6; 1 1 2; 1/6 1/2 1")
    assert r.returncode == 2 and "not reciprocal" in r.stderr


@pytest.mark.parametrize("planner, status", [("apf", "reached"), ("unicycle", "e-stop")])
def test_cli_baselines(tmp_path, planner, status):
    out = tmp_path / "r.json"
    r = _cli("navigate", FACTORY, "--planner", planner, "--out", str(out))
    assert r.returncode == 0, r.stderr
    res = json.loads(out.read_text())
    assert res["status"] == status and res["safety_score"] is None and res["min_clearance"] >= 0.3


def test_cli_unicycle_executor(tmp_path):
    out = tmp_path / "r.json"
    r = _cli("navigate", FACTORY, "--planner", "fahp", "--preference", "dist", "--executor", "unicycle",
             "--out", str(out))
    assert r.returncode == 0, r.stderr
    res = json.loads(out.read_text())
    world = fahp.world.load_world(FACTORY)
    ex = execute(world, navigate(world, make_planner("fahp", "dist")))  # the CLI drives what the API drives
    assert res["executor"] == "unicycle" and res["status"] == ex.status and len(res["path"]) == len(ex.path) > 500




def test_cli_weights_fuzzy_and_buckley():
    r = _cli("weights", "--rm", "1 4 6; 1/4 1 2; 1/6 1/2 1", "--d", "1.5")
    assert r.returncode == 0 and "FAHP extent (d = 1.5) weights: 0.8766 0.1234 0.0000" in r.stdout
    r = _cli("weights", "--rm", "1 4 6; 1/4 1 2; 1/6 1/2 1", "--d", "1.5", "--method", "buckley")
    w = fahp.objective_weights(fahp.RM_DIST, "buckley", 1.5)
    assert r.returncode == 0 and "FAHP buckley (d = 1.5) weights: " + " ".join(f"{x:.4f}" for x in w) in r.stdout


def test_cli_ahp_navigation_matches_the_committed_result(tmp_path):
    out = tmp_path / "r.json"
    r = _cli("navigate", FACTORY, "--planner", "ahp", "--preference", "safety", "--out", str(out))
    assert r.returncode == 0, r.stderr
    res, committed = json.loads(out.read_text()), json.loads((fahp.paths.RESULTS / "navigation_ahp_safety.json").read_text())
    assert res["path"] == committed["path"] and res["d"] is None and res["weights"] == committed["weights"]


def test_summary_splits_table5_rank1_into_forced_and_unforced():
    from fahp import cli, report

    # the target bearing (-73.72 deg, alternative 184) is fitted to the paper's rank 1 at d <= 0.7
    assert cli._forced_d(report.paper_table("table5")) == [0.5, 0.6, 0.7]
    lines = cli._summary()  # on the committed data/results
    assert ("Table 5: rank 1 agrees at 5/11 values of d (3 forced by the fitted target bearing, 2 unforced), "
            "whole top five at 0/11") in lines
    assert "Table 6: rank 1 agrees at 0/11 values of d, whole top five at 0/11" in lines


def test_summary_counts_a_copy_of_the_paper_as_three_forced(tmp_path, monkeypatch):
    from fahp import cli, report

    report.paper_table("table5").to_csv(tmp_path / "table5.csv", index=False)
    monkeypatch.setattr(cli.paths, "RESULTS", tmp_path)
    assert cli._summary() == ["Table 5: rank 1 agrees at 11/11 values of d (3 forced by the fitted target bearing, "
                              "8 unforced), whole top five at 11/11"]


def test_docs_cli_lists_every_status_the_code_sets():
    import re

    src = "\n".join(p.read_text() for p in (ROOT / "fahp").glob("*.py"))
    code = set(re.findall(r'status = "([a-z_-]+)"|NavigationResult\("([a-z_-]+)"', src))
    code = {a or b for a, b in code} - {"stopped"}  # the unicycle's "stopped" leaves fahp.execute as "e-stop"
    table = (ROOT / "docs" / "cli.md").read_text().split("## Statuses", 1)[1].split("\n## ", 1)[0]
    documented = set(re.findall(r"^\| `([a-z_-]+)` \|", table, flags=re.M))
    assert {"reached", "blocked", "looping", "max_steps", "no_route", "e-stop"} <= code
    assert documented == code


# --- reproduce: the notebook scheduler, with the kernel replaced by a fake (real execution: nbmake, .ci/run) ---

def _fake_notebooks(tmp_path, monkeypatch, fail=()):
    """Seven empty notebooks in tmp_path and an _execute that records the order they start in."""
    import threading
    import time

    from fahp import cli

    names = ["01-a", "02-b", "03-c", "07-comparison", "08-benchmark", "09-speed", "10-x"]
    for n in names:
        (tmp_path / f"{n}.ipynb").write_text("{}")
    started, lock = [], threading.Lock()

    def fake(path, timeout, clients=None):
        with lock:
            started.append(path.name[:2])
        if path.name[:2] in fail:  # at once, while the others are still running
            raise cli.CliError(f"{path.name}: cell 3 failed: ZeroDivisionError")
        time.sleep(0.2)

    monkeypatch.setattr(cli.paths, "NOTEBOOKS", tmp_path)
    monkeypatch.setattr(cli.paths, "RESULTS", tmp_path / "results")
    monkeypatch.setattr(cli.paths, "FIGURES", tmp_path / "figures")
    monkeypatch.setattr(cli, "_execute", fake)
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
    # Serially 08 comes after 01-07 and stops the run; in parallel it starts first, beside 07, and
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

    from fahp import cli

    nbs = [Path(f"{n}.ipynb") for n in ("01-a", "02-b", "07-c", "08-d", "09-e")]
    assert [p.name[:2] for p in cli._longest_first(nbs)] == ["08", "07", "01", "02", "09"]
    assert [p.name[:2] for p in cli._longest_first(nbs[:2])] == ["01", "02"]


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
        raise cli.CliError(f"{path.name}: DeadKernelError: Kernel died")

    def ctrl_c(*args, **kwargs):  # the user presses Ctrl-C while the main thread waits
        while len(registered) < 2:
            time.sleep(0.01)
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "_execute", fake)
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

    monkeypatch.setattr(cli, "_execute", fake)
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
