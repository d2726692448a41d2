import hashlib

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from PIL import Image  # noqa: E402

from fahp import paths  # noqa: E402
from fahp.planners.subgoal import Planner, navigate  # noqa: E402
from fahp.present import animate
from fahp.sim.io import world_from_dict  # noqa: E402

SMALL = world_from_dict({"name": "small", "bounds": [0, 0, 8, 12], "obstacles": [{"rect": [3, 5, 2, 2]}],
                         "start": [4, 11, -1.5708], "goal": [4, 1]})


@pytest.fixture(scope="module")
def run():
    p = Planner("fahp", "dist", d=1.5, rotation="printed")
    return p, navigate(SMALL, p)


def test_evaluations_recompute_every_decision_of_the_run(run):
    p, r = run
    decisions, evs = animate.evaluations(SMALL, p, r)
    assert r.status == "reached" and len(evs) == len(decisions) == r.decisions >= 3
    for k, (d, ev) in enumerate(zip(decisions, evs)):
        i = next(j for j, q in enumerate(r.path) if np.array_equal(q, d.pose))
        # the chosen sub-goal is where the robot is two poses later (a turn in place, then the move)
        assert np.allclose(ev.points[ev.choice], r.path[i + 2, :2]) or np.allclose(ev.points[ev.choice], r.path[i + 1, :2])
        assert ev.safety[ev.choice] == pytest.approx(r.subgoal_safety[k])


def test_evaluations_reject_a_run_of_another_planner(run):
    _, r = run
    other = Planner("ahp", "safety", rotation="turn")
    with pytest.raises(ValueError, match="does not match"):
        animate.evaluations(SMALL, other, r)


def test_subgoal_gif_has_a_frame_per_decision_and_is_reproducible(run, tmp_path, monkeypatch):
    monkeypatch.setattr(paths, "FIGURES", tmp_path)
    p, r = run
    digests = []
    for _ in range(2):
        animate.subgoal_gif(SMALL, p, r, "a", dpi=40)
        digests.append(hashlib.sha256((tmp_path / "a.gif").read_bytes()).hexdigest())
    assert digests[0] == digests[1]
    with Image.open(tmp_path / "a.gif") as im:
        assert im.n_frames == r.decisions + 1


def test_dense_gif_samples_the_path(run, tmp_path, monkeypatch):
    monkeypatch.setattr(paths, "FIGURES", tmp_path)
    _, r = run
    animate.dense_gif(SMALL, r, "d", frames=4, dpi=40)
    with Image.open(tmp_path / "d.gif") as im:
        assert im.n_frames == 4


def _two_axes():
    import matplotlib.pyplot as plt

    fig, (ax_all, ax) = plt.subplots(1, 2, figsize=(3.0, 1.6))
    ax_all.add_patch(matplotlib.patches.Rectangle((2, 2), 3, 3, color="0.6"))
    ax_all.set_xlim(0, 10)
    ax_all.set_ylim(0, 10)
    ax.plot([0, 10], [0, 10], color="C0")
    ax.set_title("decision")
    (trail,) = ax_all.plot([], [], color="C3", lw=2, zorder=10)
    return fig, ax_all, ax, trail


def _frame(ax, trail, k):
    trail.set_data([1, 1 + k], [8, 8 - k])
    ax.set_xlim(k, k + 4)
    ax.set_ylim(k, k + 4)
    ax.set_title(f"frame {k}")


def test_a_kept_background_gives_the_frames_a_full_redraw_gives(tmp_path, monkeypatch):
    # The GIF's frames are drawn over a background kept from the first draw; each must look as if the
    # whole figure had been drawn for it (to within the GIF's palette).
    monkeypatch.setattr(paths, "FIGURES", tmp_path)
    fig, _, ax, trail = _two_axes()
    animate._write(fig, lambda k: _frame(ax, trail, k), 3, "w", fps=2, dpi=60, close_up=ax, overlay=(trail,))
    with Image.open(tmp_path / "w.gif") as im:
        frames = []
        for k in range(im.n_frames):
            im.seek(k)
            frames.append(np.asarray(im.convert("RGB"), dtype=int))
    assert len(frames) == 3
    for k in range(3):
        ref_fig, _, ref_ax, ref_trail = _two_axes()
        ref_fig.set_dpi(60)
        ref_fig.canvas.draw()
        ref_fig.set_layout_engine("none")
        _frame(ref_ax, ref_trail, k)
        ref_fig.canvas.draw()
        ref = np.asarray(Image.fromarray(np.asarray(ref_fig.canvas.buffer_rgba()).copy()).convert("RGB"), dtype=int)
        assert ref.shape == frames[k].shape
        off = np.abs(ref - frames[k]).max(axis=2) > 48  # beyond what the palette moves a colour
        assert off.mean() < 0.002, (k, off.sum())
    assert np.abs(frames[0] - frames[2]).max(axis=2).astype(bool).mean() > 0.01  # the frames do move
