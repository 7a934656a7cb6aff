"""The Monte-Carlo push study (sturdy.study): the pushes drawn from the seed, and a small study
written whole into its folder."""

import csv
import json
import os

import pytest

pytest.importorskip("sturdy.sim", reason="needs MuJoCo (pip install mujoco)")
from sturdy import study  # noqa: E402

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def test_the_pushes_are_drawn_from_the_seed_within_their_ranges():
    a = study.samples(50, seed=3, duration=1.0, max_force=200.0, durations=(0.05, 0.2))
    assert a == study.samples(50, seed=3, duration=1.0, max_force=200.0, durations=(0.05, 0.2))
    assert a != study.samples(50, seed=4, duration=1.0, max_force=200.0, durations=(0.05, 0.2))
    assert all(0 <= s.magnitude <= 200 and 0 <= s.angle < 360 and 0 <= s.time <= 1.0
               and 0.05 <= s.duration <= 0.2 for s in a)
    assert [s.index for s in a] == list(range(50))


def test_a_push_points_along_its_angle_and_falls_in_the_nearest_sector():
    s = study.Sample(0, 100.0, 90.0, 0.2, 0.1)
    fx, fz = s.push().force
    assert abs(fx) < 1e-12 and abs(fz - 100.0) < 1e-12
    sectors = {a: study.Sample(0, 1.0, a, 0.0, 0.1).sector() for a in (10, 100, 185, 280, 350)}
    assert sectors == {10: "forward", 100: "up", 185: "backward", 280: "down", 350: "forward"}


def test_a_small_study_writes_its_tables_plot_and_summary(tmp_path):
    out = str(tmp_path / "study")
    task = os.path.join(ROOT, "tasks", "stand_shift.ron")
    args = [task, "--pushes", "2", "--controllers", "qp", "--hold", "0.5", "--jobs", "1", "--out", out]
    assert study.main(args) == 0
    with open(os.path.join(out, "pushes.csv")) as f:
        rows = list(csv.DictReader(f))
    assert [r["push"] for r in rows] == ["-1", "0", "1"]
    assert rows[0]["survived"] == "1", rows[0]["failure"]  # the unpushed plan
    assert all(r["survived"] in ("0", "1") and float(r["rho"]) > 0 for r in rows)
    with open(os.path.join(out, "survival.csv")) as f:
        table = list(csv.DictReader(f))
    assert sum(int(r["pushes"]) for r in table if r["sector"] == "all") == 2
    summary = json.load(open(os.path.join(out, "study.json")))
    assert summary["plans"]["stand_shift"]["unpushed"] == {"qp": "survived"}
    for name in ("survival.png", "survival.svg"):
        assert os.path.getsize(os.path.join(out, name)) > 1000
    assert not [n for n in os.listdir(out) if ".tmp" in n]
    # An output folder holds one study.
    with pytest.raises(SystemExit):
        study.main(args)


def test_pushes_on_a_3d_robot_are_spread_over_the_sphere_and_sorted_by_nearest_axis():
    a = study.samples(2000, seed=3, duration=1.0, spatial=True)
    import numpy as np

    d = np.array([s.direction() for s in a])
    assert np.allclose(np.linalg.norm(d, axis=1), 1.0)
    # Uniform on the sphere: each axis's mean near 0, each |component|'s mean near 1/2.
    assert np.abs(d.mean(axis=0)).max() < 0.05
    assert np.abs(np.abs(d).mean(axis=0) - 0.5).max() < 0.03
    counts = {x: sum(s.sector() == x for s in a) for x in study.SECTORS}
    assert all(abs(n - 2000 / 6) < 60 for n in counts.values()), counts
    left = study.Sample(0, 10.0, 90.0, 0.0, 0.1, elevation=0.0)
    assert left.sector() == "left" and np.allclose(left.push().force, (0.0, 10.0, 0.0))
    assert study.Sample(0, 10.0, 90.0, 0.0, 0.1, elevation=-60.0).sector() == "down"
    # A planar push takes four draws (the studies in docs/closed_loop.md were drawn so); a 3D
    # push a fifth, its elevation, after them.
    draws = np.random.default_rng(3).uniform(size=10)
    planar, spatial = study.samples(2, seed=3, duration=1.0), study.samples(2, seed=3, duration=1.0, spatial=True)
    assert planar[0].elevation is None and abs(planar[1].magnitude - 400.0 * draws[4]) < 1e-9
    assert abs(spatial[1].magnitude - 400.0 * draws[5]) < 1e-9
