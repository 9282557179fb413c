"""WrenchBench from Python: wrench decomposition methods, measures, scenes and results.

Arrays carry one row per effector, as the effectors of a ``bench decompose`` line: positions
``r`` are n x 3 [m], wrenches ``h`` are n x 6 ``[fx, fy, fz, tx, ty, tz]`` [N, N m], all in the
object frame {o} at the centre of mass, each applied by the effector to the object.

>>> import numpy as np, wrenchbench as wb
>>> r = np.array([[-0.5, 0, 0], [0.5, 0, 0]])
>>> h = np.array([[3.0, 0, 0, 0, 0, 0], [-1.0, 0, 0, 0, 0, 0]])
>>> res = wb.decompose("opt", r, h, s=0, w=0.5)   # Donner2018 Fig. 2, third case
>>> res.status, round(res.F_I, 6)
('ok', 1.0)

Bad input (unknown method or parameter, out-of-range value, wrong array shape) raises
``wrenchbench.InputError`` (a ``ValueError``) with the same message as the ``bench`` command;
a method that does not apply or fails numerically returns a result whose ``status`` says so.
The GIL is released during solves, series and scene recordings.
"""

from __future__ import annotations

import numpy as _np

from . import _core
from ._core import InputError, Measures, Method, Result, __version__

__all__ = [
    "InputError",
    "Measures",
    "Method",
    "Result",
    "decompose",
    "decompose_series",
    "measures",
    "methods",
    "query",
    "read_results",
    "run_scene",
    "scenes",
]

_STATUS_NAMES = _np.array(["ok", "not_applicable", "failed"])
_PROBLEM_KEYS = ("mass", "rotational_inertia", "commanded_acceleration", "linear_velocity",
                 "angular_velocity")


def methods():
    """Every method of the catalogue: a list of dicts with ``id``, ``name``, ``reference``,
    ``summary``, ``capabilities`` and ``params`` (each with ``name``, ``type``, ``default``,
    ``unit``, ``doc`` and ``min``/``max`` (reals and real lists also ``min_open``/``max_open``:
    the bound itself excluded) or ``choices``)."""
    return _core.methods()


def scenes():
    """Every scene of the catalogue, with its scenarios, truth and parameters."""
    return _core.scenes()


def decompose(method, r, h, *, mass=None, rotational_inertia=None, commanded_acceleration=None,
              linear_velocity=None, angular_velocity=None, cost_s=0, cost_w=0.5, **params):
    """Decomposes one problem with ``method`` configured by ``params`` (e.g. ``s=0, w=0.5`` for
    ``opt``) and returns a :class:`Result` (h_M, h_I as n x 6 views, F_I, T_I, gamma, cost,
    status, message, iterations, certificate, measures).

    Optional inputs, per effector: ``mass`` (n) [kg], ``rotational_inertia`` (n x 3 x 3)
    [kg m^2], ``commanded_acceleration`` (n x 6) [m/s^2, rad/s^2]; of the object:
    ``linear_velocity``, ``angular_velocity`` (3) [m/s, rad/s]. ``cost_s``, ``cost_w`` weigh
    the cost J (Donner2018 eq. 17) behind ``gamma`` and ``cost``, as ``bench decompose
    --cost-s/--cost-w`` do; they are not the method's own parameters."""
    return Method(method, **params).decompose(
        r, h, mass=mass, rotational_inertia=rotational_inertia,
        commanded_acceleration=commanded_acceleration, linear_velocity=linear_velocity,
        angular_velocity=angular_velocity, cost_s=cost_s, cost_w=cost_w)


def decompose_series(method, r, h=None, *, warm_start=True, cost_s=0, cost_w=0.5, mass=None,
                     rotational_inertia=None, commanded_acceleration=None, linear_velocity=None,
                     angular_velocity=None, **params):
    """Decomposes T samples in order, warm-started along the series (as ``bench run`` does on
    time series) unless ``warm_start=False``.

    ``h`` is T x n x 6; ``r`` and every optional input are either per sample (leading T) or
    shared by all samples. ``r`` may instead be a dict from :func:`run_scene`, whose arrays are
    then used. Returns a dict of arrays: ``h_M``, ``h_I`` (T x n x 6, NaN where a sample did not
    decompose), ``F_I``, ``T_I``, ``F_I_nullspace``, ``T_I_nullspace``, ``gamma``, ``cost``,
    ``plausibility_violation``, ``iterations``, ``warm_started`` (bool: the solver started
    from the previous sample's solution), ``solve_ns``, ``status`` (strings),
    ``status_code`` (0 ok, 1 not_applicable, 2 failed) and ``messages`` ({sample: text})."""
    inputs = {"mass": mass, "rotational_inertia": rotational_inertia,
              "commanded_acceleration": commanded_acceleration,
              "linear_velocity": linear_velocity, "angular_velocity": angular_velocity}
    if isinstance(r, dict):
        if h is not None:
            raise TypeError("decompose_series: pass either a run_scene() dict or r and h")
        run = r
        r, h = run["r"], run["h"]
        for key in _PROBLEM_KEYS:
            if inputs[key] is None and key in run:
                inputs[key] = run[key]
    elif h is None:
        raise TypeError("decompose_series: missing h")
    m = Method(method, **params)
    m.warm_start = warm_start
    out = m.decompose_series(r, h, cost_s=cost_s, cost_w=cost_w, **inputs)
    out["status"] = _STATUS_NAMES[out["status_code"]]
    return out


def measures(r, h, h_M, *, linear_velocity=None, angular_velocity=None, cost_s=0, cost_w=0.5):
    """The measures of Donner2018 Sec. IV (F_I, T_I of eq. 28, gamma of eq. 29, cost J of
    eq. 17, load shares alpha of eq. 25, energy shares beta of eq. 26-27 with the object twist,
    plausibility violation) for ``h_M`` (n x 6) as the manipulation part of ``h``."""
    return _core.measures(r, h, h_M, linear_velocity=linear_velocity,
                          angular_velocity=angular_velocity, cost_s=cost_s, cost_w=cost_w)


def run_scene(scene, seed=1, **params):
    """Records scene ``scene`` with its parameters (e.g. ``duration_s=2``, ``scenario=...``;
    see :func:`scenes`) into a dict of numpy arrays, one entry per sample: ``time_s`` (T),
    ``r`` (T x n x 3), ``h`` (T x n x 6), ``F_I_truth``, ``T_I_truth`` (NaN where no truth is
    known), ``h_I_truth`` (T x n x 6), ``F_I_reference``, ``T_I_reference``, ``h_I_reference``,
    ``object_position`` (T x 3), ``object_heading`` (T), and where the scene gives them
    ``mass``, ``rotational_inertia``, ``commanded_acceleration``, ``linear_velocity``,
    ``angular_velocity``; plus ``scene``, ``scenario``, ``seed`` and the effective ``params``.
    The result can be passed to :func:`decompose_series`."""
    return _core.run_scene(scene, seed, **params)


def query(path, sql):
    """A read-only SQL query of a results database as a pandas DataFrame (NULL as NaN/None)."""
    import pandas as pd

    columns, data = _core.query(str(path), sql)
    return pd.DataFrame({name: values for name, values in zip(columns, data)}, columns=columns)


def read_results(path, experiment=None, wide=False):
    """The ``summary`` view of a results database (written by ``bench run``) as a pandas
    DataFrame: one row per experiment, entry, run, scene, scenario, method and metric. With
    ``experiment`` only that experiment's rows; with ``wide=True`` one column per metric."""
    df = query(path, "SELECT experiment, entry, run, scene, scenario, method, metric, value "
                     "FROM summary")
    if experiment is not None:
        if experiment not in set(df["experiment"]):
            known = ", ".join(sorted(set(df["experiment"]))) or "none"
            raise InputError(f"experiment '{experiment}' is not in {path} (known: {known})")
        df = df[df["experiment"] == experiment].reset_index(drop=True)
    df["value"] = df["value"].astype(float)
    if wide:
        keys = ["experiment", "entry", "run", "scene", "scenario", "method"]
        df = df.pivot_table(index=keys, columns="metric", values="value", aggfunc="first",
                            dropna=False, sort=False).reset_index()
        df.columns.name = None
    return df
