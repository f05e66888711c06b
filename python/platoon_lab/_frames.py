"""pandas DataFrames of the engine's arrays (``as_frame=True``): tidy tables, one row per
observation, the column names the CLI's CSVs use. pandas is optional: it is imported only
when a frame is asked for."""

import numpy as np


def pandas():
    """The pandas module, or an ImportError saying that ``as_frame=True`` needs it."""
    try:
        import pandas as pd
    except ImportError as e:
        raise ImportError(
            "as_frame=True needs pandas, which is not installed: pip install pandas "
            "(or pip install \"./python[pandas]\" from the repository); "
            "without it, call with as_frame=False for dicts of numpy arrays"
        ) from e
    return pd


def columns(table):
    """A DataFrame of a dict of equal-length columns."""
    return pandas().DataFrame(table)


def simulate(out):
    """``t``, ``x``, ``v``, ``spacing`` [time, car] as ``trajectories`` (t, car, x, v, spacing:
    the rows of the CLI's ``simulate --out`` CSV, car 1 the leader) and the traces as one
    ``traces`` table (car, t, v, v_ahead, spacing, in_window)."""
    pd = pandas()
    t = out.pop("t")
    x, v, spacing = out.pop("x"), out.pop("v"), out.pop("spacing")
    samples, cars = x.shape
    out["trajectories"] = pd.DataFrame({
        "t": np.repeat(t, cars),
        "car": np.tile(np.arange(1, cars + 1), samples),
        "x": x.ravel(),
        "v": v.ravel(),
        "spacing": spacing.ravel(),
    })
    parts = []
    for tr in out["traces"]:
        n = len(tr["t"])
        parts.append(pd.DataFrame({
            "car": np.full(n, tr["car"]),
            "t": tr["t"],
            "v": tr["v"],
            "v_ahead": tr["v_ahead"],
            "spacing": tr["spacing"],
            "in_window": np.arange(n) >= tr["window_start"],
        }))
    out["traces"] = (pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(
        {"car": [], "t": [], "v": [], "v_ahead": [], "spacing": [], "in_window": []}))
    return out


def std_curve(out):
    """The per-car arrays as one ``curve`` table (car, mean, sd, reference, amplification,
    amplification_sd, amplitude_ratio, amplitude_ratio_sd; the ratios are NaN at car 1,
    which has no car ahead) and ``per_seed`` as a long
    table (seed, car, std)."""
    pd = pandas()
    mean = out.pop("mean")
    cars = mean.size
    gap = np.full(min(cars, 1), np.nan)
    out["curve"] = pd.DataFrame({
        "car": np.arange(1, cars + 1),
        "mean": mean,
        "sd": out.pop("sd"),
        "reference": out.pop("reference"),
        "amplification": np.concatenate([gap, out.pop("amplification")]),
        "amplification_sd": np.concatenate([gap, out.pop("amplification_sd")]),
        "amplitude_ratio": np.concatenate([gap, out.pop("amplitude_ratio")]),
        "amplitude_ratio_sd": np.concatenate([gap, out.pop("amplitude_ratio_sd")]),
    })
    out["per_seed"] = long_curves(out["per_seed"][np.newaxis], [0], out["seeds"]).drop(
        columns="set")
    return out


def long_curves(curves, sets, seeds):
    """Curves [set, seed, car] as a long table (set, seed, car, std)."""
    p, k, cars = curves.shape
    return pandas().DataFrame({
        "set": np.repeat(np.asarray(sets), k * cars),
        "seed": np.tile(np.repeat(np.asarray(seeds, dtype=np.uint64), cars), p),
        "car": np.tile(np.arange(1, cars + 1), p * k),
        "std": curves.ravel(),
    })


def run_batch(out, full, seeds):
    """A batch's curves as a long table; with ``full``, also its per-run ``runs`` table (set,
    seed, collisions, non_finite, min_spacing)."""
    if not full:
        return long_curves(out, range(out.shape[0]), seeds)
    p, k, _ = out["curves"].shape
    seeds = out["seeds"]
    out["curves"] = long_curves(out["curves"], range(p), seeds)
    out["runs"] = pandas().DataFrame({
        "set": np.repeat(np.arange(p), k),
        "seed": np.tile(np.asarray(seeds, dtype=np.uint64), p),
        "collisions": out.pop("collisions").ravel(),
        "non_finite": out.pop("non_finite").ravel(),
        "min_spacing": out.pop("min_spacing").ravel(),
    })
    return out


def platoon_csv(out):
    """``time`` and ``speeds`` [car, sample] as one ``speeds`` table: the time column, then
    one column per car named as in the file (m/s)."""
    table = {out["time_column"]: out.pop("time")}
    for name, v in zip(out["columns"], out.pop("speeds")):
        table[name] = v
    out["speeds"] = columns(table)
    return out


def transfer(out):
    """The estimate's series as one ``spectrum`` table (omega, gain, phase, coherence, and
    theory_gain where the model has a linear theory)."""
    table = {k: out.pop(k) for k in ["omega", "gain", "phase", "coherence", "theory_gain"]
             if k in out}
    out["spectrum"] = columns(table)
    return out


def compare(out):
    """``runs`` as a table (label, model, rmse, rmspe, the per-seed RMSE's mean and s.d.,
    collisions) and ``pairs`` as a table (a, b and their labels, diff_mean, ci95_lo, ci95_hi,
    verdict, and Table 1's measure: table1_diff, table1_ci95_lo, table1_ci95_hi,
    table1_verdict)."""
    pd = pandas()
    runs = out["runs"]
    out["runs"] = pd.DataFrame({
        "label": [r["label"] for r in runs],
        "model": [r["model"] for r in runs],
        "rmse": [r["rmse"] for r in runs],
        "rmspe": [r["rmspe"] for r in runs],
        "rmse_per_seed_mean": [r["rmse_per_seed_summary"]["mean"] for r in runs],
        "rmse_per_seed_sd": [r["rmse_per_seed_summary"]["sd"] for r in runs],
        "collisions": [r["collisions"] for r in runs],
    })
    pairs = out["pairs"]
    out["pairs"] = pd.DataFrame({
        "a": [p["a"] for p in pairs],
        "b": [p["b"] for p in pairs],
        "a_label": [runs[p["a"]]["label"] for p in pairs],
        "b_label": [runs[p["b"]]["label"] for p in pairs],
        "diff_mean": [p["diff_mean"] for p in pairs],
        "ci95_lo": [p["ci95"][0] for p in pairs],
        "ci95_hi": [p["ci95"][1] for p in pairs],
        "verdict": [p["verdict"] for p in pairs],
        "table1_diff": [p["table1"]["diff"] for p in pairs],
        "table1_ci95_lo": [p["table1"]["ci95"][0] for p in pairs],
        "table1_ci95_hi": [p["table1"]["ci95"][1] for p in pairs],
        "table1_verdict": [p["table1"]["verdict"] for p in pairs],
    })
    return out


def occupancy(out):
    """Adds ``cells``: one row per cell (spacing bin outer, speed bin inner, as ``counts``
    [spacing bin, speed bin]) with its edges, its count and its share of the samples, and the
    ``against`` input's on the same cells."""
    pd = pandas()
    se, ve = np.asarray(out["spacing_edges"]), np.asarray(out["speed_edges"])
    counts = np.asarray(out["counts"])
    ns, nv = counts.shape
    table = {
        "spacing_lo": np.repeat(se[:-1], nv),
        "spacing_hi": np.repeat(se[1:], nv),
        "speed_lo": np.tile(ve[:-1], ns),
        "speed_hi": np.tile(ve[1:], ns),
        "count": counts.ravel(),
        "share": counts.ravel() / max(int(out["samples"]), 1),
    }
    if "against" in out:
        other = np.asarray(out["against"]["counts"])
        table["against_count"] = other.ravel()
        table["against_share"] = other.ravel() / max(int(out["against"]["samples"]), 1)
    out["cells"] = pd.DataFrame(table)
    return out


def field(out):
    """Adds ``cells``: one row per cell (time cell outer, space cell inner, as ``speed``
    [time cell, space cell]) with its edges and its speed, flow and density (NaN: no
    vehicle), the CLI's ``field --out`` CSV."""
    pd = pandas()
    te, xe = np.asarray(out["t_edges"]), np.asarray(out["x_edges"])
    nt, nx = len(te) - 1, len(xe) - 1
    out["cells"] = pd.DataFrame({
        "t_start": np.repeat(te[:-1], nx),
        "t_end": np.repeat(te[1:], nx),
        "x_start": np.tile(xe[:-1], nt),
        "x_end": np.tile(xe[1:], nt),
        "speed": out["speed"].ravel(),
        "flow": out["flow"].ravel(),
        "density": out["density"].ravel(),
    })
    return out
