"""Speed benchmark: what a decision, a scan and a navigation cost (notebook 09).

Run from the repository root::

    python benchmarks/speed.py            # writes data/results/speed.csv

Every figure is the median over many repetitions after a warm-up, all measured
in the same run, on the machine described in the CSV's ``machine`` rows. It is
a benchmark, not a test: nothing here asserts a time. A real LRF delivers a
scan every 25 ms; the CSV states how far below that period a decision is, and
its ``limit``/``within`` columns compare the per-cycle figures with the limits
of :data:`LIMITS` (machine-dependent: the numbers are only as quiet as the machine).
"""

from __future__ import annotations

import argparse
import csv
import os
import platform
import sys
import time

import numpy as np

import fahp
from fahp import model, paths
from fahp.experiments.factory import load_factory
from fahp.planners import apf
from fahp.planners.cycle import _evaluate
from fahp.planners.memory import PointMap, hit_points
from fahp.planners.subgoal import Planner, feasible_beams, navigate
from fahp.sim.io import world_from_dict
from fahp.sim.lrf import scan
from fahp.sim.oracle import Oracle
from fahp.sim.raster import occupancy_grid

LRF_PERIOD = 25e-3  #: [s] scan period of a typical LRF (e.g. SICK LMS1xx at 40 Hz; Hokuyo UTM-30LX 25 ms)
#: Per-cycle limits, in each row's unit (the CSV's limit and within columns): a FAHP cycle in a fiftieth of
#: the LRF period, its decision in a tenth of that, declared before the code was timed.
LIMITS = {
    "decision, O(gamma) weights": 50.0,
    "feasibility check of the free beams": 300.0,
    "FAHP cycle (scan + feasibility + decision)": 500.0,
}


def median_time(f, repeat: int, number: int, warmup: int = 20) -> float:
    """Median over ``repeat`` timings of ``number`` calls, per call [s]."""
    for _ in range(warmup):
        f()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            f()
        times.append((time.perf_counter() - t0) / number)
    return float(np.median(times))


def world_with_edges(n_edges: int, seed: int = 0):
    """A 40 m x 40 m world with ``n_edges`` obstacle edges (rectangles, 4 edges each, walls excluded),
    a quarter of them within 6 m of the robot at the centre."""
    rng = np.random.default_rng(seed)
    rects, n = [], n_edges // 4
    while len(rects) < n:
        near = len(rects) < max(1, n // 4)
        c = rng.uniform(14, 26, 2) if near else rng.uniform(1, 39, 2)
        w, h = rng.uniform(0.2, 1.0, 2)
        if np.hypot(c[0] + w / 2 - 20, c[1] + h / 2 - 20) < 1.0:
            continue  # keep the robot's spot free
        rects.append({"rect": [round(float(c[0]), 3), round(float(c[1]), 3), round(float(w), 3), round(float(h), 3)]})
    return world_from_dict({"name": f"edges-{n_edges}", "bounds": [0, 0, 40, 40], "obstacles": rects,
                            "start": [20, 20, 0.0], "goal": [39, 39]})


def run(repeat: int = 200) -> list[dict]:
    rows = []
    world = load_factory()
    robot = world.robot
    lrf = robot.sensor
    pose = np.array([18.25, 36.5, -np.pi / 2])  # notebook 03's scan pose
    ranges = scan(world, pose, lrf)
    planner = Planner("fahp", "dist")  # the model's FAHP_dist (fahp.model), as in the factory runs
    r_s, radius = robot.sensor_range, robot.radius
    (reach, free_at), = planner.radii(robot)
    gamma = int((ranges >= free_at - 1e-9).sum())

    # The headline: 501 candidates, all free (an open hall), AHP_dist (every weight non-zero), default O2.
    open_ranges = np.full(lrf.beams, r_s)
    ahp_dist = Planner("ahp", "dist")
    t_dec = median_time(lambda: _evaluate(ahp_dist, pose, open_ranges, world.goal, radius, lrf, reach, free_at, None, None),
                        repeat, 50)
    rows.append({"quantity": "decision, O(gamma) weights", "value": t_dec * 1e6, "unit": "us", "n": lrf.beams,
                 "note": f"501 free candidates, AHP_dist, O2 {model.ROTATION}, O1 {model.O1}; {LRF_PERIOD / t_dec:.0f}x below a 25 ms LRF period"})
    t_pair = median_time(lambda: _evaluate(ahp_dist, pose, open_ranges, world.goal, radius, lrf, reach, free_at, None, None, pairwise=True), max(5, repeat // 10), 3, warmup=2)
    rows.append({"quantity": "decision, explicit pairwise matrices", "value": t_pair * 1e6, "unit": "us", "n": lrf.beams,
                 "note": f"three 501x501 matrices (Eqs. 6-8); {t_pair / t_dec:.0f}x slower than O(gamma)"})
    t_fac = median_time(lambda: _evaluate(planner, pose, ranges, world.goal, radius, lrf, reach, free_at, None, None), repeat, 50)
    rows.append({"quantity": "decision, factory scan, FAHP_dist", "value": t_fac * 1e6, "unit": "us", "n": gamma,
                 "note": f"{gamma} alternatives in the safety zones of notebook 03's scan, the model's FAHP_dist as in the factory runs"})
    # The sensed feasibility test, against a memory holding the hits of a whole factory run (the worst case).
    memory = PointMap(world.bounds, radius)
    for q in navigate(world, planner).path:
        memory.add(hit_points(q, scan(world, q, lrf), lrf))
    hits = hit_points(pose, ranges, lrf)
    r0, kappa = model.sensed_clearance(radius, lrf.resolution)
    t_feas = median_time(lambda: memory.capsules_blocked(pose, lrf, reach, r0, kappa, hits), repeat, 20)
    rows.append({"quantity": "feasibility check of the free beams", "value": t_feas * 1e6, "unit": "us", "n": lrf.beams,
                 "note": f"sensed: every beam's move against the scan's {len(hits)} hits and a memory of "
                         f"{len(memory.points)} points (a whole factory run's)"})
    oracle = Oracle(world)
    t_truth = median_time(lambda: feasible_beams(oracle, robot, pose, ranges), repeat, 20)
    rows.append({"quantity": "feasibility from the truth (comparison)", "value": t_truth * 1e6, "unit": "us",
                 "n": gamma, "note": "exact segment clearance of every free beam's move to the true obstacles: "
                                     "the oracle rule the sensed check replaced"})

    def cycle():
        r = scan(world, pose, lrf)
        h = hit_points(pose, r, lrf)
        feasible = ~memory.capsules_blocked(pose, lrf, reach, r0, kappa, h)
        return _evaluate(planner, pose, r, world.goal, radius, lrf, reach, free_at, feasible, None)

    t_cycle = median_time(cycle, repeat, 20)
    rows.append({"quantity": "FAHP cycle (scan + feasibility + decision)", "value": t_cycle * 1e6, "unit": "us",
                 "n": gamma, "note": "one sensed decision at notebook 03's pose, the model's FAHP_dist"})
    for n_edges in (50, 200, 1000):
        w = world_with_edges(n_edges)
        p = np.array([20.0, 20.0, 0.3])
        t = median_time(lambda: scan(w, p, lrf), repeat, 20)
        rows.append({"quantity": f"scan, {n_edges} obstacle edges", "value": t * 1e6, "unit": "us", "n": n_edges,
                     "note": "501 beams, exact ray casting, culled to the 2 m range (+4 walls)"})
    t_nav = median_time(lambda: navigate(world, planner), max(5, repeat // 20), 1, warmup=2)
    r = navigate(world, planner)
    rows.append({"quantity": "factory navigation, FAHP_dist", "value": t_nav, "unit": "s", "n": r.decisions,
                 "note": f"status {r.status}; {r.decisions} decisions incl. scans, turns and the sensed checks"})
    params = apf.APF()

    def grid():
        return apf.potentials(occupancy_grid(world, params.resolution, pad=1), world.goal, radius, params)

    field = grid()
    xy = pose[:2].copy()
    t_apf = median_time(lambda: apf.gradient(field, xy), repeat, 50)
    rows.append({"quantity": "APF cycle (gradient at the robot)", "value": t_apf * 1e6, "unit": "us", "n": 1,
                 "note": "bilinear interpolation on the 0.1 m grid; the grid is built once"})
    t_grid = median_time(grid, 5, 1, warmup=1)
    rows.append({"quantity": "APF potential grid build", "value": t_grid, "unit": "s", "n": field.total.size,
                 "note": "distance_transform_edt + potentials, factory at 0.1 m"})
    rows.extend(_dwa_rows(world, pose, repeat))
    for r in rows:
        limit = LIMITS.get(r["quantity"])
        r["limit"] = "" if limit is None else f"<= {limit:g} {r['unit']}"
        r["within"] = "" if limit is None else str(r["value"] <= limit)
    return rows


def _dwa_rows(world, pose, repeat):
    from fahp.planners import dwa
    from fahp.sim.loop import run as run_loop

    d = dwa.DWA()
    lrf = world.robot.sensor
    memory = PointMap(world.bounds, world.robot.radius + d.margin)
    memory.add(hit_points(pose, scan(world, pose, lrf), lrf))
    vel = (0.3, 0.0)
    t = median_time(lambda: dwa.evaluate_window(d, world.robot, pose, vel, world.goal, memory), repeat, 10)
    r = run_loop(world, d)  # a whole factory run: the window on the point memory, as the benchmark runs it
    per_cycle = float(np.median(r.cycle_cpu))
    return [{"quantity": "DWA cycle (velocity window)", "value": t * 1e6, "unit": "us",
             "n": d.v_samples * d.omega_samples, "note": "all (v, omega) samples rolled out and scored"},
            {"quantity": "DWA cycle in a factory run (scan + memory + window)", "value": per_cycle * 1e6, "unit": "us",
             "n": r.v.size, "note": f"median CPU per cycle over the {r.v.size} cycles of one run, status {r.status}"}]


def _map_rows(repeat: int, factory_cycle: float) -> list[dict]:
    """A 4000 x 4000-cell ROS map (benchmarks/gridmap_speed.py's synthetic office floor): its load, and a
    sensed FAHP cycle on it as on the factory (a memory of 40 m of scans behind the robot)."""
    import tempfile

    from gridmap_speed import office_floor, write  # this folder is on sys.path when run as a script

    from fahp.sim.gridmap import load_map_world

    grid = office_floor()
    start, goal = (12.0, 10.5, 0.0), (180.0, 10.5)
    with tempfile.TemporaryDirectory() as tmp:
        path = write(tmp, grid, "PPM")
        load_map_world(path, start=start, goal=goal)  # warm: numba's cache, the image decoder
        t_load = median_time(lambda: load_map_world(path, start=start, goal=goal), max(3, repeat // 40), 1, warmup=0)
        world = load_map_world(path, start=start, goal=goal)
    robot, lrf, planner = world.robot, world.robot.sensor, Planner("fahp", "dist")
    (reach, free_at), = planner.radii(robot)
    r0, kappa = model.sensed_clearance(robot.radius, lrf.resolution)
    pose = np.array([52.0, 10.5, 0.3])  # in the corridor, near doors, past a cross corridor
    memory = PointMap(world.bounds, robot.radius)
    for x in np.arange(pose[0] - 40.0, pose[0], 0.5):
        q = np.array([x, 10.5, 0.0])
        memory.add(hit_points(q, scan(world, q, lrf), lrf))

    def cycle():
        r = scan(world, pose, lrf)
        h = hit_points(pose, r, lrf)
        feasible = ~memory.capsules_blocked(pose, lrf, reach, r0, kappa, h)
        return _evaluate(planner, pose, r, world.goal, robot.radius, lrf, reach, free_at, feasible, None)

    t_cycle = median_time(cycle, repeat, 20)
    load_note = (f"a 200 m office floor at 0.05 m: {len(world.obstacles)} rectangles, {world.edge_count} segments "
                 "(benchmarks/gridmap_speed.py)")
    cycle_note = (f"{t_cycle / factory_cycle:.2f}x the factory's cycle; a memory of {len(memory.points)} points "
                  "from 40 m of corridor")
    return [{"quantity": "4000 x 4000 map load (YAML, PGM, rectangles, World)", "value": t_load, "unit": "s",
             "n": grid.size, "note": load_note, "limit": "<= 2 s", "within": str(t_load <= 2.0)},
            {"quantity": "FAHP cycle on the 4000 x 4000 map", "value": t_cycle * 1e6, "unit": "us", "n": lrf.beams,
             "note": cycle_note, "limit": "<= 2x the factory's", "within": str(t_cycle <= 2 * factory_cycle)}]


#: The scanners the navigator's decision is timed for: (beams, field of view [deg], period [s], what it is).
SCANNERS = ((181, 180.0, 0.1, "a 1 deg scanner at 10 Hz"),
            (501, 180.0, LRF_PERIOD, "the paper's LRF (0.36 deg)"),
            (811, 270.0, 1 / 15, "a SICK TiM5xx (0.33 deg over 270 deg, 15 Hz)"),
            (1081, 270.0, 1 / 25, "a SICK LMS1xx (0.25 deg over 270 deg, 25 Hz)"))

NAVIGATOR = "navigator decision per scan"


def _navigator_rows(repeat: int) -> list[dict]:
    """:meth:`fahp.planners.navigator.Navigator.decide` on one LaserScan-shaped scan of each of
    :data:`SCANNERS` (25 m range, read at r_s), FAHP_safe at notebook 03's factory pose with a memory of the
    scans of 30 m of the run before it: the REP 117 reading, the hit points, the memory and the sub-goal
    search. Each call is a whole decision (the turn it asks for is not made, so no call is the check
    after a turn)."""
    from types import SimpleNamespace

    from fahp.planners.navigator import Navigator
    from fahp.sim.robot import LRF

    world = load_factory()
    pose = np.array([18.25, 36.5, -np.pi / 2])
    rows = []
    for beams, fov_deg, period, what in SCANNERS:
        fov = np.radians(fov_deg)
        lrf = LRF(beams, fov, range=25.0)

        def message(q):
            r = scan(world, q, lrf).astype(np.float32)
            return SimpleNamespace(angle_min=float(np.float32(-fov / 2)), angle_increment=float(np.float32(fov / (beams - 1))),
                                   range_min=0.05, range_max=25.0, ranges=np.where(r >= 25.0, np.inf, r))

        nav = Navigator("fahp_safe")
        for y in np.arange(pose[1] + 30.0, pose[1], -1.0):  # the memory of the way there
            q = np.array([pose[0], y, pose[2]])
            nav.decide(message(q), q, world.goal)
        msg = message(pose)

        def decide():
            nav._run.pending = None  # every call a whole decision
            return nav.decide(msg, pose, world.goal)

        t = median_time(decide, max(20, repeat // 4), 10)
        rows.append({"quantity": f"{NAVIGATOR}, {beams} beams over {fov_deg:g} deg", "value": t * 1e6, "unit": "us",
                     "n": beams, "note": f"{what}: {period * 1e3:.1f} ms period, {period / t:.0f}x the decision; "
                                         f"FAHP_safe, a memory of {len(nav._run.memory.points)} points"})
    return rows


def machine() -> list[dict]:
    import numba
    import scipy

    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next((line.split(":", 1)[1].strip() for line in f if line.startswith("model name")), cpu)
    except OSError:
        pass
    info = {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__, "numba": numba.__version__, "fahp": fahp.__version__, "os": f"{platform.system()} {platform.release()}"}
    return [{"quantity": f"machine: {k}", "value": "", "unit": "", "n": "", "note": v, "limit": "", "within": ""}
            for k, v in info.items()]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=200, help="repetitions per figure (default 200)")
    ap.add_argument("--out", default=str(paths.RESULTS / "speed.csv"))
    ap.add_argument("--only", choices=("navigator",), default=None,
                    help="re-time only the navigator's rows, keeping the CSV's others as they were measured")
    args = ap.parse_args(argv)
    if args.only == "navigator":
        with open(args.out, newline="") as f:
            kept = [r for r in csv.DictReader(f) if not r["quantity"].startswith(NAVIGATOR)]
        at = next(i for i, r in enumerate(kept) if r["quantity"].startswith("machine:"))
        new = _navigator_rows(args.repeat)
        for r in new:
            r["limit"] = r["within"] = ""
        rows = kept[:at] + new + kept[at:]
    else:
        rows = run(args.repeat)
        cycle = next(r["value"] for r in rows if r["quantity"] == "FAHP cycle (scan + feasibility + decision)") * 1e-6
        rows += _map_rows(args.repeat, cycle) + _navigator_rows(args.repeat) + machine()
    with open(args.out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["quantity", "value", "unit", "n", "note", "limit", "within"])
        w.writeheader()
        for r in rows:
            if isinstance(r["value"], float):
                r["value"] = f"{r['value']:.4g}"
            w.writerow(r)
    for r in rows:
        print(f"{r['quantity']:45s} {r['value']:>10} {r['unit']:3s} {r['limit']:>10} {r['within']:5s} {r['note']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
