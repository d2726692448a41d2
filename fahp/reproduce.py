"""``python -m fahp reproduce``: execute every notebook, each in a fresh kernel, and save it.

:func:`run_notebooks` runs them several at a time (one per usable CPU by
default), the longest first, prints one line per notebook, and saves each
with its outputs free of timings and random widget ids, so a re-run changes
no committed byte; a failing cell, a cell timeout or a dead kernel ends it
with a one-line :class:`NotebookError`, and Ctrl-C kills the running kernels
and saves nothing. :func:`reproduce` then rewrites the README's verdict rows
from the tables (:func:`fahp.present.report.readme_with_verdicts`) and returns
the paper-vs-ours summary (:func:`fahp.present.report.summary_lines`).
"""

from __future__ import annotations

import os
import time

from . import paths

__all__ = ["NotebookError", "notebooks", "execute_notebook", "run_notebooks", "reproduce"]


class NotebookError(Exception):
    """A notebook failed: one line naming the notebook and the cell."""


def notebooks(selected=None) -> list:
    """The numbered notebooks, in order; only those whose names start with one of ``selected`` if given."""
    nbs = sorted(paths.NOTEBOOKS.glob("[0-9][0-9]-*.ipynb"))
    if selected:
        nbs = [p for p in nbs if any(p.name.startswith(s) for s in selected)]
        if not nbs:
            raise NotebookError(f"no notebook matches {selected}")
    return nbs


def execute_notebook(path, timeout: int, clients: list | None = None) -> None:
    """Run one notebook top to bottom in a fresh kernel and save it with its outputs.

    ``clients``: a list the notebook's client is appended to, so that the caller can stop its kernel.
    A failing cell, a cell timeout and a dead kernel raise a one-line :class:`NotebookError`.
    """
    import nbformat
    from nbclient import NotebookClient
    from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError

    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(
        nb, timeout=timeout, kernel_name="python3", record_timing=False,
        # One print may reach the notebook as several stream outputs, split wherever the kernel's
        # flush timer fell; merging consecutive ones makes the saved outputs the same on every run.
        coalesce_streams=True,
        # The kernel warns on stderr that its local TCP transport is unencrypted; keep the progress lines clean.
        extra_arguments=["--IPKernelApp.log_level=ERROR"],
        resources={"metadata": {"path": str(path.parent)}},
    )
    if clients is not None:
        clients.append(client)
    try:
        client.execute()
    except (CellTimeoutError, DeadKernelError) as e:
        first = str(e).strip().splitlines()[0] if str(e).strip() else ""
        raise NotebookError(f"{path.name}: {type(e).__name__}: {first}") from None
    except CellExecutionError as e:
        cell = next(
            (i for i, c in enumerate(nb.cells)
             if any(o.get("output_type") == "error" for o in c.get("outputs", []))),
            None,
        )
        last = str(e).strip().splitlines()[-1] if str(e).strip() else type(e).__name__
        raise NotebookError(f"{path.name}: cell {cell} failed: {last}") from None
    for c in nb.cells:
        c.metadata.pop("execution", None)
    nbformat.write(_stable_widget_ids(nb), path)


def _stable_widget_ids(nb):
    """Replace the random model ids of saved ipywidgets (notebook 10) by numbered ones, so a re-run changes no byte."""
    import nbformat

    state = nb.metadata.get("widgets", {}).get("application/vnd.jupyter.widget-state+json", {}).get("state", {})
    if not state:
        return nb
    text = nbformat.writes(nb)
    for k, old in enumerate(list(state)):
        text = text.replace(old, f"fahp-widget-{k:03d}")
    return nbformat.reads(text, as_version=4)


#: Notebooks a parallel ``reproduce`` starts first, in this order: the placements with Table 8 and the
#: GIFs (07) and the benchmark's re-run sample (08) are two thirds of its time, so the short ones fill
#: the cores round them.
_LONGEST_FIRST = ("07-", "08-")


def _longest_first(nbs):
    """``nbs`` with the :data:`_LONGEST_FIRST` notebooks moved to the front, the rest in their order."""
    rank = {p: next((i for i, s in enumerate(_LONGEST_FIRST) if p.name.startswith(s)), len(_LONGEST_FIRST))
            for p in nbs}
    return sorted(nbs, key=rank.__getitem__)


def _usable_cpus() -> int:
    """The CPUs this process may run on (its affinity mask where the OS has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _timed_execute(nb, timeout: int, clients: list | None = None) -> float:
    t0 = time.perf_counter()
    execute_notebook(nb, timeout, clients)
    return time.perf_counter() - t0


def _kill_kernels(clients) -> None:
    """Kill the kernels of running notebook clients (their threads then end with a dead kernel, unsaved)."""
    for client in clients:
        process = getattr(getattr(getattr(client, "km", None), "provisioner", None), "process", None)
        if process is not None:
            try:
                process.kill()
            except OSError:
                pass


def run_notebooks(nbs, jobs: int, timeout: int) -> None:
    """Execute ``nbs``, ``jobs`` at a time (each in its own kernel), longest first; one line per notebook.

    With ``jobs`` > 1 a line is printed as a notebook finishes, its time the wall time it took
    beside the others. On a failure no further notebook is started; the running ones finish, then
    the first failure is raised. On Ctrl-C the running kernels are killed and nothing is saved.
    """
    from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait

    n = len(nbs)
    if jobs == 1:
        for k, nb in enumerate(nbs, 1):
            print(f"[{k}/{n}] {nb.name} ...", end=" ", flush=True)
            try:
                seconds = _timed_execute(nb, timeout)
            except NotebookError:
                print("FAILED", flush=True)
                raise
            print(f"ok ({seconds:.1f} s)", flush=True)
        return
    print(f"running {n} notebooks, {jobs} at a time", flush=True)
    failure, done, clients = None, 0, []
    queue = list(_longest_first(nbs))
    with ThreadPoolExecutor(jobs) as pool:
        running = {}
        try:
            while queue or running:
                while queue and len(running) < jobs and failure is None:
                    nb = queue.pop(0)
                    running[pool.submit(_timed_execute, nb, timeout, clients)] = nb
                if not running:
                    break
                finished, _ = wait(running, return_when=FIRST_COMPLETED)
                for fut in finished:
                    nb = running.pop(fut)
                    done += 1
                    try:
                        print(f"[{done}/{n}] {nb.name} ok ({fut.result():.1f} s)", flush=True)
                    except Exception as e:  # a NotebookError names the cell; anything else is shown as it is
                        print(f"[{done}/{n}] {nb.name} FAILED", flush=True)
                        failure = failure or (e if isinstance(e, NotebookError) else NotebookError(f"{nb.name}: {e!r}"))
        except BaseException:  # Ctrl-C: the kernels are in sessions of their own and would run on
            queue.clear()
            _kill_kernels(clients)
            raise
    if failure is not None:
        raise failure


def reproduce(only=None, jobs: int | None = None, timeout: int = 1800) -> list[str]:
    """Execute the notebooks (those starting with the prefixes ``only``, default all), ``jobs`` at a time
    (default one per usable CPU), and return the paper-vs-ours summary lines.

    Raises
    ------
    NotebookError
        If no notebook matches ``only``, ``jobs < 1``, or a notebook fails.
    """
    from .present import report

    nbs = notebooks(only)
    if jobs is not None and jobs < 1:
        raise NotebookError(f"--jobs must be >= 1, got {jobs}")
    jobs = max(1, min(len(nbs), _usable_cpus() if jobs is None else jobs))
    paths.RESULTS.mkdir(parents=True, exist_ok=True)
    paths.FIGURES.mkdir(parents=True, exist_ok=True)
    if nbs:
        run_notebooks(nbs, jobs, timeout)
    readme = paths.ROOT / "README.md"
    if readme.exists() and all((paths.RESULTS / name).exists() for name in report.VERDICT_INPUTS):
        # the verdict rows follow the regenerated tables
        text = readme.read_text(encoding="utf-8")
        new = report.readme_with_verdicts(text)
        if new != text:
            readme.write_text(new, encoding="utf-8")
    return report.summary_lines()
