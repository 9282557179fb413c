"""Tests of the Python module wrenchbench against the C++ framework (the bench CLI and the
results database) and against independent numpy computations of the paper's formulas."""

import json
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import wrenchbench as wb

BENCH = os.environ.get("WB_BENCH", "")
SOURCE_DIR = os.environ.get("WB_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
FIG2 = os.path.join(SOURCE_DIR, "experiments", "examples", "donner2018_fig2.jsonl")
needs_bench = pytest.mark.skipif(not os.path.exists(BENCH), reason="WB_BENCH (the bench binary) not set")


def skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def grasp_matrix(r):
    """G (6 x 6n) of Donner2018 eq. 1: h_o = sum [f_i; r_i x f_i + t_i]."""
    blocks = []
    for ri in r:
        g = np.eye(6)
        g[3:, :3] = skew(ri)
        blocks.append(g)
    return np.hstack(blocks)


def eq28(r, h_I):
    """F_I, T_I of Donner2018 eq. 28, written out independently of the framework."""
    f = h_I[:, :3]
    t_o = np.cross(r, f) + h_I[:, 3:]
    return 0.5 * np.linalg.norm(f, axis=1).sum(), 0.5 * np.linalg.norm(t_o, axis=1).sum()


def cost(h, w=0.5):
    """J of Donner2018 eq. 17 with s = 0."""
    return ((1 - w) * np.linalg.norm(h[:, :3], axis=1) + w * np.linalg.norm(h[:, 3:], axis=1)).sum()


def random_grasp(rng, n):
    return rng.uniform(-0.5, 0.5, (n, 3)), rng.normal(0.0, 5.0, (n, 6))


def fig2_problems():
    with open(FIG2) as f:
        lines = [json.loads(line) for line in f if line.strip()]
    problems = []
    for line in lines:
        r = np.array([e["position"] for e in line["effectors"]], dtype=float)
        h = np.array([e["force"] + e.get("torque", [0, 0, 0]) for e in line["effectors"]],
                     dtype=float)
        problems.append((line["id"], r, h))
    return problems


# ---------------------------------------------------------------------------------------------
# Catalogue


def test_methods_catalogue_lists_params_with_defaults_and_bounds():
    methods = {m["id"]: m for m in wb.methods()}
    assert {"pm", "pinv", "opt", "virtual_linkage", "beam2d"} <= set(methods)
    assert "Donner2018 eq. 7" in methods["pinv"]["reference"]
    assert "Donner2018" in methods["opt"]["reference"] and "eq. 17" in methods["opt"]["reference"]
    opt = {p["name"]: p for p in methods["opt"]["params"]}
    assert opt["w"]["type"] == "real" and opt["w"]["default"] == 0.5
    assert (opt["w"]["min"], opt["w"]["max"]) == (0.0, 1.0)
    assert opt["w"]["max_open"] is True and opt["w"]["min_open"] is False  # w in [0, 1)
    assert opt["s"]["default"] == 0 and (opt["s"]["min"], opt["s"]["max"]) == (0, 1)
    assert opt["backend"]["choices"] == ["ipm", "ipopt"] and opt["backend"]["default"] == "ipm"
    assert methods["opt"]["capabilities"]["iterative"] is True
    assert methods["beam2d"]["capabilities"]["max_effectors"] == 2


@needs_bench
def test_methods_catalogue_matches_bench_list():
    out = subprocess.run([BENCH, "list", "methods"], capture_output=True, text=True, check=True)
    for m in wb.methods():
        assert m["id"] in out.stdout


def test_scenes_catalogue():
    scenes = {s["id"]: s for s in wb.scenes()}
    assert scenes["walker"]["scenarios"] == ["turning", "obstacle"]
    beam = {p["name"]: p for p in scenes["beam"]["params"]}
    assert beam["duration_s"]["unit"] == "s" and beam["duration_s"]["min"] == 0.1


# ---------------------------------------------------------------------------------------------
# Decompositions


def test_pinv_equals_numpy_pseudoinverse():
    # A simple grasp first (Donner2018 Fig. 2: 3 N against 1 N on a 1 m bar), then random ones.
    rng = np.random.default_rng(7)
    cases = [(np.array([[-0.5, 0, 0], [0.5, 0, 0]]),
              np.array([[3.0, 0, 0, 0, 0, 0], [-1.0, 0, 0, 0, 0, 0]]))]
    cases += [random_grasp(rng, n) for n in (2, 3, 5)]
    for r, h in cases:
        g = grasp_matrix(r)
        expected = (np.linalg.pinv(g) @ g @ h.reshape(-1)).reshape(-1, 6)  # h_M = G†G h (eq. 7)
        res = wb.decompose("pinv", r, h)
        assert res.status == "ok"
        # 1e-12 relative to the wrench scale: two pseudoinverse algorithms (6 x 6 Gram matrix
        # vs numpy's SVD) agree to round-off times a small condition number.
        scale = np.abs(h).max()
        np.testing.assert_allclose(res.h_M, expected, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(res.h_I, h - expected, rtol=0, atol=1e-12 * scale)
        F_I, T_I = eq28(r, h - expected)
        assert res.F_I == pytest.approx(F_I, rel=1e-12, abs=1e-12 * scale)
        assert res.T_I == pytest.approx(T_I, rel=1e-12, abs=1e-12 * scale)
    # The simple grasp by hand: equal shares of the 2 N resultant, so h_I = ±2 N and F_I = 2 N.
    res = wb.decompose("pinv", *cases[0])
    np.testing.assert_allclose(res.h_M[:, 0], [1.0, 1.0], atol=1e-14)
    assert res.F_I == pytest.approx(2.0, abs=1e-14)


def test_opt_reproduces_donner2018_fig2():
    # Fig. 2: 2 N by one agent, 1 N + 1 N together, 3 N against 1 N: the plausible internal
    # force is 0, 0 and 1 N. The interior-point method stops at a relative duality gap of about
    # 1e-9 or below, hence 1e-7.
    expected = {"fig2-1": 0.0, "fig2-2": 0.0, "fig2-3": 1.0}
    for pid, r, h in fig2_problems():
        if pid in expected:
            res = wb.decompose("opt", r, h, s=0, w=0.5)
            assert res.status == "ok", res.message
            assert res.F_I == pytest.approx(expected[pid], abs=1e-7)
            assert res.certificate["backend"] == "ipm"
            if pid == "fig2-3":  # the others have one zero force, where the feasible set collapses
                assert res.iterations > 0 and res.certificate["duality_gap"] < 1e-9


@needs_bench
def test_opt_equals_bench_decompose():
    out = subprocess.run([BENCH, "decompose", "--method", "opt", "--param", "s=0", "--param",
                          "w=0.5", "--input", FIG2], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    lines = [json.loads(line) for line in out.stdout.splitlines()]
    problems = fig2_problems()
    assert len(lines) == len(problems) >= 4
    for line, (pid, r, h) in zip(lines, problems):
        res = wb.decompose("opt", r, h, s=0, w=0.5)
        assert line["id"] == pid and line["status"] == res.status == "ok"
        # The same code on the same input, and JSON carries every digit: identical numbers.
        np.testing.assert_array_equal(res.h_M, np.array(line["manipulation"]))
        np.testing.assert_array_equal(res.h_I, np.array(line["internal"]))
        assert (res.F_I, res.T_I, res.gamma, res.cost) == (line["F_I"], line["T_I"],
                                                           line["gamma"], line["cost"])
        assert res.iterations == line["iterations"]
        c = res.certificate
        if res.iterations == 0:  # the CLI prints residuals only for iterative answers
            assert "duality_gap" not in line
        else:
            assert (c["primal_residual"], c["dual_residual"], c["duality_gap"]) == (
                line["primal_residual"], line["dual_residual"], line["duality_gap"])


def test_measures_match_result_and_paper_formulas():
    rng = np.random.default_rng(3)
    r, h = random_grasp(rng, 4)
    res = wb.decompose("opt", r, h, s=0, w=0.5)
    m = wb.measures(r, h, res.h_M)
    assert (m.F_I, m.T_I, m.gamma, m.cost) == (res.F_I, res.T_I, res.gamma, res.cost)
    F_I, T_I = eq28(r, h - res.h_M)
    assert m.F_I == pytest.approx(F_I, rel=1e-12)
    assert m.T_I == pytest.approx(T_I, rel=1e-12)
    assert m.cost == pytest.approx(cost(res.h_M), rel=1e-12)
    assert m.gamma == pytest.approx(1 - cost(res.h_M) / cost(h), rel=1e-12)  # eq. 29
    assert m.plausibility_violation <= 1e-9 * np.abs(h).max()
    assert m.alpha_f.shape == (4,) and m.alpha_f.sum() == pytest.approx(1.0, abs=1e-12)
    assert np.isnan(m.energy_flow_internal)  # no twist given
    m2 = wb.measures(r, h, res.h_M, linear_velocity=[1, 0, 0], angular_velocity=[0, 0, 1])
    assert np.isfinite(m2.energy_flow_internal) and m2.beta.shape == (4,)


def test_dynamic_inputs_reach_the_method():
    rng = np.random.default_rng(5)
    r, h = random_grasp(rng, 3)
    mass = np.array([1.0, 2.0, 3.0])
    inertia = np.stack([np.diag([0.1, 0.2, 0.3]) * (k + 1) for k in range(3)])
    assert wb.decompose("inertia_weighted", r, h).status == "not_applicable"
    res = wb.decompose("inertia_weighted", r, h, mass=mass, rotational_inertia=inertia)
    assert res.status == "ok"
    # Verginis Remark 1: G* = M Gᵀ (G M Gᵀ)⁻¹, h_M = G* G h, M = blkdiag(m_i I, J_i).
    g = grasp_matrix(r)
    big_m = np.zeros((18, 18))
    for k in range(3):
        big_m[6 * k:6 * k + 3, 6 * k:6 * k + 3] = mass[k] * np.eye(3)
        big_m[6 * k + 3:6 * k + 6, 6 * k + 3:6 * k + 6] = inertia[k]
    expected = big_m @ g.T @ np.linalg.solve(g @ big_m @ g.T, g @ h.reshape(-1))
    np.testing.assert_allclose(res.h_M, expected.reshape(-1, 6), atol=1e-11 * np.abs(h).max())


# ---------------------------------------------------------------------------------------------
# Errors


def test_unknown_method_raises_with_the_frameworks_message():
    r, h = np.zeros((2, 3)), np.zeros((2, 6))
    with pytest.raises(wb.InputError, match="did you mean 'pinv'") as err:
        wb.decompose("pinvv", r, h)
    assert isinstance(err.value, ValueError)
    if os.path.exists(BENCH):  # the same text as the command line's
        out = subprocess.run([BENCH, "decompose", "--method", "pinvv"], input="",
                             capture_output=True, text=True)
        assert out.returncode == 2 and str(err.value) in out.stderr


def test_bad_parameters_raise():
    r, h = np.zeros((2, 3)), np.zeros((2, 6))
    with pytest.raises(wb.InputError, match=r"w: value 2 is outside \[0, "):
        wb.decompose("opt", r, h, w=2.0)
    with pytest.raises(wb.InputError, match="backend: 'cvx' is not one of ipm|ipopt"):
        wb.decompose("opt", r, h, backend="cvx")
    with pytest.raises(wb.InputError, match="squeeze"):
        wb.decompose("pinv", r, h, squeeze=1.0)
    with pytest.raises(wb.InputError, match="cost_w"):
        wb.decompose("pinv", r, h, cost_w=1.0)


def test_bad_shapes_raise():
    with pytest.raises(wb.InputError, match=r"r: expected an array of shape \(n x 3\)"):
        wb.decompose("pinv", np.zeros((2, 2)), np.zeros((2, 6)))
    with pytest.raises(wb.InputError, match="r: does not match the 3 effectors of h"):
        wb.decompose("pinv", np.zeros((2, 3)), np.zeros((3, 6)))
    with pytest.raises(wb.InputError, match=r"h: expected an array of shape \(n x 6\)"):
        wb.decompose("pinv", np.zeros((2, 3)), np.zeros(12))
    with pytest.raises(wb.InputError, match="mass: does not match"):
        wb.decompose("pinv", np.zeros((2, 3)), np.zeros((2, 6)), mass=[1.0])
    with pytest.raises(wb.InputError, match="mass: expected an array of real numbers"):
        wb.decompose("pinv", np.zeros((2, 3)), np.zeros((2, 6)), mass=["heavy", "light"])


def test_numerical_trouble_is_a_status_not_an_exception():
    r = np.array([[-0.5, 0, 0], [0.5, 0, 0]])
    h = np.array([[np.nan, 0, 0, 0, 0, 0], [1.0, 0, 0, 0, 0, 0]])
    res = wb.decompose("opt", r, h)
    assert res.status == "failed" and res.message == "input holds NaN or Inf" and not res.ok
    assert np.isnan(res.F_I) and np.isnan(res.gamma)
    res = wb.decompose("beam2d", np.zeros((3, 3)), np.ones((3, 6)))
    assert res.status == "not_applicable" and "beam2d applies to 2..2 effectors" in res.message


# ---------------------------------------------------------------------------------------------
# Views, not copies


def test_results_are_views_of_the_result_object():
    rng = np.random.default_rng(1)
    r, h = random_grasp(rng, 3)
    res = wb.decompose("pinv", r, h)
    a, b = res.h_M, res.h_M
    assert a.base is res and np.shares_memory(a, b)  # two reads, one buffer
    assert a.shape == (3, 6) and a.flags.c_contiguous and not a.flags.writeable
    assert not np.shares_memory(res.h_M, res.h_I)
    expected = a.copy()
    del res
    np.testing.assert_array_equal(a, expected)  # the view keeps the result alive


def test_series_and_scene_arrays_are_handed_over_without_copy():
    run = wb.run_scene("random", seed=3, scenario="general", duration_s=0.5, dt_s=0.01,
                       effectors_min=3, effectors_max=3)
    for key in ("r", "h", "time_s", "F_I_truth"):
        assert not run[key].flags.owndata and type(run[key].base).__name__ == "PyCapsule"
    out = wb.decompose_series("pinv", run)
    assert not out["h_M"].flags.owndata and type(out["h_M"].base).__name__ == "PyCapsule"
    # A non-contiguous or non-double input is converted once, not rejected.
    h32 = run["h"].astype(np.float32)
    assert wb.decompose_series("pinv", run["r"], h32)["h_M"].shape == run["h"].shape


# ---------------------------------------------------------------------------------------------
# Scenes and series


def test_series_equals_single_decompositions():
    run = wb.run_scene("beam", duration_s=0.5, squeeze_N=2.0)
    T = run["time_s"].size
    assert run["r"].shape == (T, 2, 3) and run["h"].shape == (T, 2, 6) and T > 10
    assert np.all(np.diff(run["time_s"]) > 0)
    assert run["mass"].shape == (T, 2) and run["rotational_inertia"].shape == (T, 2, 3, 3)
    out = wb.decompose_series("pinv", run)
    assert (out["status"] == "ok").all()
    for t in (0, T // 2, T - 1):
        res = wb.decompose("pinv", run["r"][t], run["h"][t])
        np.testing.assert_array_equal(out["h_M"][t], res.h_M)
        assert out["F_I"][t] == res.F_I
    # Every recorded sample balances: G h_M = G h (Donner2018 eq. 5-6), h_I internal.
    g = grasp_matrix(run["r"][T // 2])
    np.testing.assert_allclose(g @ out["h_I"][T // 2].reshape(-1), 0, atol=1e-9)


def test_series_reports_which_samples_were_warm_started():
    # opt starts every sample after the first from the previous solution (bench run's
    # iterations_warm_* count those); without the warm start, and for closed-form methods, none.
    run = wb.run_scene("beam", duration_s=0.2, squeeze_N=2.0)
    warm = wb.decompose_series("opt", run)["warm_started"]
    assert warm.dtype == np.bool_ and warm.shape == run["time_s"].shape
    assert not warm[0] and warm[1:].all()
    assert not wb.decompose_series("opt", run, warm_start=False)["warm_started"].any()
    assert not wb.decompose_series("pinv", run)["warm_started"].any()
    assert wb.decompose("opt", run["r"][0], run["h"][0]).certificate["warm_started"] is False


def test_scene_errors():
    with pytest.raises(wb.InputError, match="did you mean 'beam'"):
        wb.run_scene("bem")
    with pytest.raises(wb.InputError, match=r"duration_s: value 0 is outside"):
        wb.run_scene("beam", duration_s=0.0)


@needs_bench
def test_scene_and_series_equal_bench_run_and_read_results(tmp_path):
    db = tmp_path / "smoke.db"
    out = subprocess.run([BENCH, "run", os.path.join(SOURCE_DIR, "experiments", "smoke.toml"),
                          "--db", str(db), "--format", "none", "--progress", "none"],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    # read_results against bench query's CSV (every digit).
    df = wb.read_results(db)
    csv = subprocess.run([BENCH, "query", "SELECT * FROM summary", "--db", str(db), "--format",
                          "csv"], capture_output=True, text=True, check=True).stdout.splitlines()
    assert len(df) == len(csv) - 1 > 0
    assert list(df.columns) == csv[0].split(",")
    stored = {tuple(line.split(",")[:-1]): line.split(",")[-1] for line in csv[1:]}
    for row in df.itertuples(index=False):
        text = stored[tuple(row[:-1])]
        assert (np.isnan(row.value) and text == "") or row.value == float(text)
    wide = wb.read_results(db, experiment="smoke", wide=True)
    assert {"F_I_mean", "gamma_mean", "samples"} <= set(wide.columns)
    assert len(wide) == 2 * 3  # two scenarios x three methods
    with pytest.raises(wb.InputError, match="experiment 'walker' is not in"):
        wb.read_results(db, experiment="walker")
    # The same scene run from Python, decomposed by the same method: the stored series.
    rows = wb.query(db, "SELECT sr.scenario, sr.seed, s.sample_index, s.F_I, s.gamma "
                        "FROM series s JOIN cells c USING (cell_id) "
                        "JOIN scene_runs sr USING (scene_run_id) "
                        "JOIN method_configs mc USING (method_config_id) "
                        "WHERE mc.method = 'pinv' ORDER BY sr.scenario, s.sample_index")
    for scenario, stored_rows in rows.groupby("scenario"):
        run = wb.run_scene("random", seed=int(stored_rows["seed"].iloc[0]), scenario=scenario,
                           duration_s=1.0, dt_s=0.01, effectors_min=3, effectors_max=3)
        series = wb.decompose_series("pinv", run)
        assert len(stored_rows) == run["time_s"].size > 50
        np.testing.assert_array_equal(series["F_I"], stored_rows["F_I"].to_numpy())
        mean = wide[(wide.scenario == scenario) & (wide.method == "pinv")]["F_I_mean"].iloc[0]
        assert np.mean(series["F_I"]) == pytest.approx(mean, rel=1e-12, abs=1e-12)


def test_read_results_errors(tmp_path):
    with pytest.raises(wb.InputError):
        wb.read_results(tmp_path / "missing.db")


# ---------------------------------------------------------------------------------------------
# The GIL


def long_series(seed, samples=20000):
    rng = np.random.default_rng(seed)
    r = rng.uniform(-0.5, 0.5, (2, 3))
    h = rng.normal(0.0, 5.0, (samples, 2, 6))
    return r, h


def test_gil_is_released_during_a_series():
    r, h = long_series(11)
    method = wb.Method("opt")
    entered, times = threading.Event(), {}

    def work():
        times["start"] = time.monotonic()
        entered.set()
        method.decompose_series(r, h)
        times["end"] = time.monotonic()

    worker = threading.Thread(target=work)
    worker.start()
    entered.wait()
    time.sleep(0.01)  # the worker is inside decompose_series now
    woke = time.monotonic()
    worker.join(timeout=120)
    assert not worker.is_alive()
    duration = times["end"] - times["start"]
    # With the GIL held for the whole series this thread could only wake after it ended.
    assert duration > 0.05, "series too short to tell"
    assert woke - times["start"] < 0.5 * duration, (woke - times["start"], duration)


def test_two_threads_decompose_concurrently_with_serial_results():
    inputs = [long_series(seed, 3000) for seed in (1, 2)]
    serial = [wb.decompose_series("opt", r, h)["h_M"] for r, h in inputs]
    results = [None, None]
    shared = wb.Method("pinv")
    shared_results = [None, None]

    def work(k):
        results[k] = wb.decompose_series("opt", *inputs[k])["h_M"]
        shared_results[k] = shared.decompose_series(*inputs[k])["h_M"]  # one instance, serialised

    threads = [threading.Thread(target=work, args=(k,)) for k in (0, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not any(t.is_alive() for t in threads), "deadlock"
    for k in (0, 1):
        np.testing.assert_array_equal(results[k], serial[k])
        np.testing.assert_array_equal(shared_results[k],
                                      wb.decompose_series("pinv", *inputs[k])["h_M"])
