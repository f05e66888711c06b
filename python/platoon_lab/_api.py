"""The public functions: the engine's calls (``_native``) with their documentation, paths
accepted as ``os.PathLike``, and ``as_frame=True`` for pandas DataFrames. Every number,
limit and message comes from the engine."""

import os

from . import _frames
from . import _native

# Sections every docstring below shares, in numpydoc's form.
_RAISES_VALUE = """ValueError
        Bad input, with the engine's message naming the parameter, the scenario field
        (``scenario.n_vehicles``) or the file's line and column, or the limit that refused
        the request and how to raise it (``platoon_lab.set_limits(NAME=N)``)."""
_RAISES_RUN = _RAISES_VALUE + """
    MemoryError
        A run's memory could not be allocated (limits raised past what the machine holds).
    KeyboardInterrupt
        Ctrl-C during the call: the engine looks for signals between slices of its work."""
_RAISES_FRAME = """
    ImportError
        ``as_frame=True`` without pandas installed."""


def _doc(text):
    """``text`` with the shared sections filled in (``{raises_value}``, ...)."""
    def apply(f):
        f.__doc__ = (text.replace("{raises_run}", _RAISES_RUN)
                     .replace("{raises_value}", _RAISES_VALUE)
                     .replace("{raises_frame}", _RAISES_FRAME))
        return f
    return apply


@_doc("""The model registry, as ``platoon-lab models --json`` lists it.

    Returns
    -------
    list of dict
        One dict per model: ``id``, ``name``, ``source``, ``stochastic``, ``dt`` (s) and
        ``params``, each parameter with its unit, allowed range, whether it is whole, the
        preset's value and what it is.
    """)
def models():
    return _native.models()


@_doc("""One platoon run (the CLI's ``simulate``).

    Parameters
    ----------
    model : str
        Model id (``models()``): ``"ovm"``, ``"fvdm"``, ``"idm"``, ``"newell"``,
        ``"2d-idm"``, ``"sdam"``, ``"kkw"`` or ``"insensitive"``.
    params : dict, optional
        Parameter overrides, name -> number, applied to the model's preset.
    scenario : dict, optional
        The scenario in the engine's form, e.g. ``{"n_vehicles": 40, "duration": 1500,
        "window": [300, 1500]}`` (SI units; unknown keys are refused). Default the paper's.
        Without a ``window`` the std is measured from 300 s (a fifth of a shorter run) to
        the end, as the CLI does.
    seed : int, default 1
        Seed of the run's random generator.
    interval : float, optional
        Seconds between trajectory samples, a whole number of model steps (0 for none);
        default 1 s rounded to whole steps (the result's ``interval`` says which).
    as_frame : bool, default False
        Return the trajectories as pandas DataFrames (needs pandas).

    Returns
    -------
    dict
        The run summary (``steps``, ``std_speed``, ``mean_speed``, ``peak_to_peak_speed``
        (m/s per car in the window), ``min_spacing``, ``min_gap``, ``collisions``,
        ``first_collision``, ``window``, ...) with numpy
        ``t`` [time] (s) and ``x`` (m), ``v`` (m/s), ``spacing`` (m, NaN for the leader)
        [time, car], and ``traces``: for each of ``scenario["trace_cars"]`` every
        step's ``t``, ``v``, ``v_ahead``, ``spacing`` and ``window_start`` (the first sample
        inside the window). With ``as_frame=True``: ``trajectories``, a DataFrame (t, car,
        x, v, spacing; the CLI's ``--out`` CSV) in place of ``t``, ``x``, ``v``,
        ``spacing``, and ``traces`` one DataFrame (car, t, v, v_ahead, spacing, in_window).

    Raises
    ------
    {raises_run}{raises_frame}
    """)
def simulate(model, params=None, scenario=None, seed=1, interval=None, *, as_frame=False):
    if as_frame:
        _frames.pandas()
    out = _native.simulate(model, params, scenario, seed, interval)
    return _frames.simulate(out) if as_frame else out


@_doc("""The per-car std-of-speed curve over seeds ``seed, seed+1, ...`` (the CLI's ``std``).

    Parameters
    ----------
    model : str
        Model id (``models()``).
    params : dict, optional
        Parameter overrides, name -> number.
    scenario : dict, optional
        The scenario (see ``simulate``); trajectories are not recorded.
    seeds : int, default 5
        Number of seeds (runs).
    seed : int, default 1
        The first seed.
    reference : sequence of float, optional
        The std curve to score against, m/s per car; default the paper's merged field fit.
    as_frame : bool, default False
        Return the per-car and per-seed values as pandas DataFrames (needs pandas).

    Returns
    -------
    dict
        ``model``, ``seeds``, ``window``; numpy ``mean`` and ``sd`` [car] and ``per_seed``
        [seed, car] (m/s); ``collisions`` per seed, ``min_spacing``, ``reference``;
        ``amplification`` and ``amplification_sd`` [car 2..N], the per-link Γᵢ = σᵢ/σᵢ₋₁
        over the seeds, with its ``amplification_summary`` (links, mean, share above 1);
        ``amplitude_ratio``, ``amplitude_ratio_sd`` and ``amplitude_ratio_summary``, the same
        of the cars' peak-to-peak speeds in the window (Aᵢ/Aᵢ₋₁);
        ``table1``, the paper's Table 1 scores (RMSE eq. 23, RMSPE eq. 24, per-seed RMSE,
        concavity verdict). With ``as_frame=True``: ``curve``, a DataFrame (car, mean, sd,
        reference, amplification, amplification_sd, amplitude_ratio, amplitude_ratio_sd) in
        place of those arrays, and
        ``per_seed`` a DataFrame (seed, car, std).

    Raises
    ------
    {raises_run}{raises_frame}
    """)
def std_curve(model, params=None, scenario=None, seeds=5, seed=1, reference=None, *,
              as_frame=False):
    if as_frame:
        _frames.pandas()
    out = _native.std_curve(model, params, scenario, seeds, seed, reference)
    return _frames.std_curve(out) if as_frame else out


@_doc("""Table 1's errors of any std curves against a reference.

    Parameters
    ----------
    per_seed : array_like
        Std curves [seed, car], m/s.
    reference : sequence of float, optional
        The reference curve, m/s per car; default the paper's fit at cars 1..N.

    Returns
    -------
    dict
        RMSE (eq. 23) and RMSPE (eq. 24) per seed and of the seed-mean curve
        (``mean_curve_errors``), and ``concavity``, the verdict on the seed-mean curve's front.

    Raises
    ------
    {raises_value}
    """)
def score(per_seed, reference=None):
    return _native.score(per_seed, reference)


@_doc("""The paper's experiments, as the CLI's ``reproduce`` runs them.

    Returns
    -------
    list of (str, dict)
        ``(model, scenario)`` pairs: Section 5's four 2D models on the default scenario, then
        Figure 7's OVM, FVDM and IDM with leader noise. The scenarios are the dicts
        ``simulate``, ``std_curve`` and ``run_batch`` take.
    """)
def paper_experiments():
    return _native.paper_experiments()


@_doc("""The std curves of many parameter sets of one model over the same seeds, on every core.

    Parameters
    ----------
    model : str
        Model id (``models()``).
    params : list of dict or numpy structured array
        The parameter sets, each overriding the preset (a structured array's field names are
        parameter names, one set per element).
    seeds : list of int
        The seeds every set runs (common random numbers).
    scenario : dict, optional
        The scenario (see ``simulate``).
    threads : int, optional
        Threads to run on; default (or 0) every core.
    full : bool, default False
        Also return each run's collisions, non-finite flag and smallest spacing.
    as_frame : bool, default False
        Return pandas DataFrames (needs pandas).

    Returns
    -------
    numpy.ndarray or dict
        float64 [n_params, n_seeds, n_cars] (m/s), each curve bit-identical to
        ``std_curve``'s; with ``full=True`` a dict of ``curves``, ``seeds`` and
        ``collisions``, ``non_finite``, ``min_spacing`` [n_params, n_seeds]. With
        ``as_frame=True`` the curves are a DataFrame (set, seed, car, std) and, with
        ``full=True``, the runs another (set, seed, collisions, non_finite, min_spacing).

    Raises
    ------
    {raises_run}{raises_frame}
    """)
def run_batch(model, params, seeds, scenario=None, threads=None, full=False, *, as_frame=False):
    if as_frame:
        _frames.pandas()
    out = _native.run_batch(model, params, seeds, scenario, threads, full)
    return _frames.run_batch(out, full, seeds) if as_frame else out


@_doc("""Fits free parameters to a std curve or to measured trajectories (the CLI's ``calibrate``).

    Parameters
    ----------
    request : dict, optional
        The engine's calibration request (its JSON form); keyword ``fields`` add to it.
    threads : int, optional
        Threads to run on; default every core.
    progress : callable, optional
        ``progress(evaluations, best_value)`` after each generation; returning ``False``
        stops the search, which reports the best so far.
    **fields
        Request fields: ``model=`` and ``params=`` for the spec, ``free=`` (a list of dicts
        or the CLI's ``"t1,p=0:0.05"``), ``objective=`` (``{"kind": "std-curve", "seeds":
        10}``, or ``{"kind": "trajectory", "record": load_platoon_record(...)}``, a
        ``reference`` as ``"paper"`` or the path of a ``car,std`` CSV), ``budget=``,
        ``recheck_seeds=``, ...; and the identifiability profiles' options, as the CLI's
        flags: ``profile=`` (points per parameter across its bounds, default 15, 0 off),
        ``profile_mode=`` (``"profile"``: the other parameters re-optimised at each point
        from the best set; ``"slice"``: fixed at it), ``tolerance=`` (the threshold of
        trajectory fits relative to the best, default 0.05), ``profile_budget=``
        (evaluations per point, default 1 + 5 per other parameter).

    Returns
    -------
    dict
        The CLI's ``calibrate --json`` report: best parameters and value, scores, the re-check
        on fresh seeds, the history; unless ``profile=0``, ``identifiability`` (per parameter
        ``name``, ``best``, ``interval``, ``verdict`` -- ``determined``, ``weak``,
        ``unidentified`` or ``at bound`` -- and ``at_bound``), ``profile`` (``values``,
        ``objective``, ``mode``), ``threshold``, ``profile_budget`` and
        ``profile_evaluations``; per-follower fits ``follower_profiles`` instead, one block
        per follower.

    Raises
    ------
    {raises_run}
    """)
def calibrate(request=None, *, threads=None, progress=None, **fields):
    return _native.calibrate(request, threads=threads, progress=progress, **fields)


@_doc("""A 1D or 2D map of std-curve scores over model parameters (the CLI's ``sweep``).

    Parameters
    ----------
    request : dict, optional
        The engine's sweep request (its JSON form); keyword ``fields`` add to it.
    threads : int, optional
        Threads to run on; default every core.
    **fields
        Request fields: ``model=``, ``params=``, ``x=`` and ``y=`` (dicts or the CLI's
        ``"t1=0.3:1.2:10"``), ``seeds=``, ``scenario=``, ``reference=``, ...

    Returns
    -------
    dict
        The CLI's ``sweep --json`` document; each cell has the numbers of a standalone
        ``std_curve`` with its values and seeds, and its seed-mean curve.

    Raises
    ------
    {raises_run}
    """)
def sweep(request=None, *, threads=None, **fields):
    return _native.sweep(request, threads=threads, **fields)


@_doc("""The request limits every call is checked against before it allocates.

    Returns
    -------
    dict
        Limit name -> value (``updates``, ``seeds``, ``cars``, ``bytes``, ...), as the CLI's
        ``--limit`` names them.
    """)
def limits():
    return _native.limits()


@_doc("""Raises or lowers request limits for this process (the CLI's ``--limit NAME=N``).

    Parameters
    ----------
    changes : dict, optional
        Limit name -> value.
    **kwargs
        The same as keywords: ``set_limits(updates=1e11)``.

    Returns
    -------
    None

    Raises
    ------
    ValueError
        An unknown limit or a value out of its range, named.
    """)
def set_limits(changes=None, **kwargs):
    return _native.set_limits(changes, **kwargs)


@_doc("""Loads an NGSIM file, original text or data-portal CSV (the CLI's ``ngsim``).

    Parameters
    ----------
    path : str or os.PathLike
        The file, streamed in chunks (refused above the bytes limit).
    location : str, optional
        Keep only this location (``"peachtree"``, ``"us-101"``, ...).
    lane : int, optional
        Keep only this lane.
    as_frame : bool, default False
        Return ``rows`` and ``vehicles`` as pandas DataFrames (needs pandas).

    Returns
    -------
    dict
        ``rows`` (one per kept sample, SI units: vehicle, vehicle_id, line, t, x, y, v, a,
        lane, preceding, following, space_headway, time_headway) and ``vehicles`` (one per
        vehicle) as dicts of numpy columns, or DataFrames with ``as_frame=True``; the load
        ``summary`` and its ``problems`` (kind, action, count, first lines, first message).

    Raises
    ------
    {raises_value}
    KeyboardInterrupt
        Ctrl-C while the file streams in.{raises_frame}
    """)
def load_ngsim(path, location=None, lane=None, *, as_frame=False):
    if as_frame:
        _frames.pandas()
    out = _native.load_ngsim(os.fspath(path), location, lane)
    if as_frame:
        out["rows"] = _frames.columns(out["rows"])
        out["vehicles"] = _frames.columns(out["vehicles"])
    return out


@_doc("""The paper's oscillation platoons (Section 2.1) of every period of an NGSIM file.

    Parameters
    ----------
    path : str or os.PathLike
        The NGSIM file.
    location : str, optional
        Keep only this location.
    lane : int, optional
        The lane; default each period's leftmost lane.

    Returns
    -------
    list of dict
        ``period``, ``location_name``, ``lane`` and ``candidates``, each with its vehicle
        chain, leader std, growth and per-vehicle std curve ``std`` (m/s) (the CLI's
        ``ngsim FILE --platoons``).

    Raises
    ------
    {raises_value}
    """)
def platoons(path, location=None, lane=None):
    return _native.platoons(os.fspath(path), location, lane)


@_doc("""The std curve of an experiment platoon CSV (the CLI's ``platoon``).

    Parameters
    ----------
    path : str or os.PathLike
        The CSV: a time column and one speed column per car in platoon order, leader first.
    time_col : str
        The time column (s).
    speed_cols : str or list of str
        The speed columns: a glob (``"SpeedDoppler*"``), a comma-separated string or a list.
    unit : str, default "m/s"
        The speeds' unit: ``"m/s"``, ``"km/h"``, ``"mph"`` or ``"ft/s"``.
    window : (float, float), optional
        The window (s); default the longest steady part of the leader's speed, else the
        whole record (the CLI's default).
    as_frame : bool, default False
        Return the speeds as a pandas DataFrame (needs pandas).

    Returns
    -------
    dict
        ``cars``, ``std`` (m/s per car), ``samples``, ``columns``, ``unit``, ``window``,
        ``window_source``, ``steady``; ``amplification`` (Γ for cars 2..N) and
        ``amplification_summary`` as the CLI's ``platoon --json``; numpy ``time`` [sample]
        and ``speeds`` [car, sample] in m/s. With ``as_frame=True``, ``speeds`` is a
        DataFrame of the time column and one column per car (named as in the file), in
        place of ``time`` and ``speeds``.

    Raises
    ------
    {raises_value}{raises_frame}
    """)
def load_platoon_csv(path, time_col, speed_cols, unit="m/s", window=None, *, as_frame=False):
    if as_frame:
        _frames.pandas()
    window = None if window is None else tuple(window)
    out = _native.load_platoon_csv(os.fspath(path), time_col, speed_cols, unit, window)
    return _frames.platoon_csv(out) if as_frame else out


@_doc("""A measured platoon for the trajectory objective (the CLI's ``calibrate --platoon``).

    Parameters
    ----------
    path : str or os.PathLike
        The CSV.
    time_col : str
        The time column (s).
    speed_cols : str or list of str
        One speed column per car, leader first (glob, comma-separated or list).
    gap_cols : str or list of str, optional
        Each follower's gap to the car ahead, m.
    position_cols : str or list of str, optional
        Every car's position, m (instead of ``gap_cols``).
    unit : str, default "m/s"
        The speeds' unit.

    Returns
    -------
    dict
        The record in the engine's request form, for ``calibrate(objective={"kind":
        "trajectory", "record": ...})``: ``time`` [sample], ``speeds`` [car][sample] and
        ``gaps`` [follower][sample] in SI units (NaN where a value is missing).

    Raises
    ------
    {raises_value}
    """)
def load_platoon_record(path, time_col, speed_cols, gap_cols=None, position_cols=None,
                        unit="m/s"):
    return _native.load_platoon_record(os.fspath(path), time_col, speed_cols, gap_cols,
                                       position_cols, unit)


@_doc("""The empirical transfer function from car K − 1 to car K (the CLI's ``transfer``).

    Welch's cross-spectral estimate of the two cars' speeds over a window: the gain
    ``|S_xy / S_xx|``, the phase and the coherence, beside the model's linear ``|H(jω)|``
    (eq. 10) for a simulated OVM, FVDM or IDM. Give exactly one source: ``model`` (a
    simulated run), ``platoon`` (a CSV file) or ``time`` and ``speeds`` (arrays).

    Parameters
    ----------
    model : str, optional
        A simulated platoon: the model id (``models()``).
    params : dict, optional
        Simulated: parameter overrides.
    scenario : dict, optional
        Simulated: the scenario (see ``simulate``); without a ``perturbation``, Figure 7's
        Ornstein-Uhlenbeck leader noise (s.d. 0.1 m/s, 10 s), as the CLI's default.
    seed : int, default 1
        Simulated: the run's seed.
    car : int, default 2
        The follower K (2 = the first follower): the transfer is from car K − 1 to car K.
    window : (float, float), optional
        The window, s; default a simulated run's std window, a record's whole length.
    segment : float, optional
        Segment length, s, rounded down to a power of two of samples; default a quarter of
        the window.
    platoon : str or os.PathLike, optional
        A measured platoon: a CSV with a time column and one speed column per car.
    time_col : str, optional
        The platoon file's time column (s).
    speed_cols : str or list of str, optional
        The platoon file's speed columns, leader first (glob, comma-separated or list).
    unit : str, default "m/s"
        The platoon file's speed unit.
    time : array_like, optional
        A measured platoon as arrays: equally spaced sample times, s.
    speeds : array_like, optional
        With ``time``: speeds [car, sample], m/s, leader first (``load_platoon_csv``'s).
    as_frame : bool, default False
        Return the spectrum as a pandas DataFrame (needs pandas).

    Returns
    -------
    dict
        ``car``, ``window`` (s), ``dt`` (s); numpy ``omega`` (rad/s), ``gain``, ``phase``
        (rad, negative when car K lags), ``coherence`` (0 to 1) and, for models with a
        linear theory, ``theory_gain`` at the same ω; ``segment_s``, ``segment_samples``,
        ``segments`` (half-overlapping). The CLI's ``transfer --json`` bit for bit. With
        ``as_frame=True``, ``spectrum``, a DataFrame of those columns, in their place.

    Raises
    ------
    {raises_value}
        The core names ``car`` (out of range), ``segment`` (too short, or longer than half
        the window), ``window`` (shorter than two segments) or ``platoon``.
    KeyboardInterrupt
        Ctrl-C during the run: raised within 0.05 s, the run ending in the background.{raises_frame}
    """)
def transfer(model=None, params=None, scenario=None, seed=1, *, car=2, window=None,
             segment=None, platoon=None, time_col=None, speed_cols=None, unit="m/s",
             time=None, speeds=None, as_frame=False):
    if as_frame:
        _frames.pandas()
    if platoon is not None:
        platoon = os.fspath(platoon)
    window = None if window is None else tuple(window)
    # numpy arrays as lists of floats: the engine takes sequences.
    time = time.tolist() if hasattr(time, "tolist") else time
    speeds = speeds.tolist() if hasattr(speeds, "tolist") else speeds
    out = _native.transfer(model, params, scenario, seed, car=car, window=window,
                           segment=segment, platoon=platoon, time_col=time_col,
                           speed_cols=speed_cols, unit=unit, time=time, speeds=speeds)
    return _frames.transfer(out) if as_frame else out


@_doc("""The occupancy of a follower's speed–spacing plane (the CLI's ``occupancy``).

    A 2D histogram of the follower's (spacing, speed) samples over the window — the region of
    the plane it wanders over — and, with ``against``, the same of another input on the same
    edges with their overlap distance ``1 − Σ min(p, q)`` (p, q each histogram's share of its
    samples: 0 for the same shares, 1 for disjoint regions). Give exactly one source:
    ``model`` (a simulated run) or ``platoon`` (a CSV file).

    Parameters
    ----------
    model : str, optional
        A simulated platoon: the model id (``models()``).
    params : dict, optional
        Simulated: parameter overrides.
    scenario : dict, optional
        Simulated: the scenario (see ``simulate``; no leader perturbation unless it says).
    seed : int, default 1
        Simulated: the run's seed.
    car : int, default 2
        The follower (2 = the first follower).
    window : (float, float), optional
        The window, s; default a simulated run's std window, a record's whole length.
    bins : (int, int), optional
        Spacing bins and speed bins (default 40 × 40; each 1 to 1000, at most 250000 cells).
    spacing_range : (float, float), optional
        The spacing axis, m; default the joint range of the inputs' samples.
    speed_range : (float, float), optional
        The speed axis, m/s; default the joint range of the inputs' samples.
    min_cell : (float, float), optional
        The smallest spacing (m) and speed (m/s) bin of a range taken from the data
        (default 0.5 m, 0.1 m/s): narrower data are padded around.
    platoon : str or os.PathLike, optional
        A measured platoon: a CSV with a time column, speed columns and gap or position
        columns.
    time_col : str, optional
        The platoon file's time column (s).
    speed_cols : str or list of str, optional
        The platoon file's speed columns, leader first.
    gap_cols : str or list of str, optional
        The platoon file's gap columns (bumper to bumper, m), one per follower.
    position_cols : str or list of str, optional
        Instead of ``gap_cols``: the cars' positions, leader first.
    unit : str, default "m/s"
        The platoon file's speed unit.
    vehicle_length : float, default 5.0
        A record's car length, m: spacing = gap + the car ahead's length.
    against : str or os.PathLike, optional
        A model id (run on the same scenario) or another platoon file (read with the same
        columns) to compare with.
    against_params : dict, optional
        ``against`` a model: its parameter overrides.
    against_seed : int, optional
        ``against`` a model: its seed (default ``seed``).
    as_frame : bool, default False
        Also give ``cells``, a pandas DataFrame with one row per cell: ``spacing_lo``,
        ``spacing_hi`` (m), ``speed_lo``, ``speed_hi`` (m/s), ``count`` and ``share`` (of the
        samples), and with ``against`` its ``against_count`` and ``against_share``.

    Returns
    -------
    dict
        The CLI's ``occupancy --json`` bit for bit: ``car``, ``window`` (s), ``dt`` (s),
        numpy ``spacing_edges`` (m) and ``speed_edges`` (m/s), ``spacing_axis`` and
        ``speed_axis`` (``cell``, ``range``: given, data or padded, ``min_cell``,
        ``data_range``), ``counts`` (a numpy array [spacing bin, speed bin]), ``samples``,
        ``outside``; with ``against`` also ``against`` (``window``, ``dt``, ``counts``,
        ``samples``, ``outside``) and ``distance`` (``kind`` "overlap", ``value``).

    Raises
    ------
    {raises_value}
        The core names ``car`` (out of range), ``bins``, ``spacing_range``, ``speed_range``,
        ``min_cell``, ``window`` or ``vehicle_length``; ``against: ...`` for the other input.{raises_frame}
    """)
def occupancy(model=None, params=None, scenario=None, seed=1, *, car=2, window=None, bins=None,
              spacing_range=None, speed_range=None, min_cell=None, platoon=None, time_col=None,
              speed_cols=None, gap_cols=None, position_cols=None, unit="m/s",
              vehicle_length=5.0, against=None, against_params=None, against_seed=None,
              as_frame=False):
    if as_frame:
        _frames.pandas()
    if platoon is not None:
        platoon = os.fspath(platoon)
    if against is not None:
        against = os.fspath(against)
    window = None if window is None else tuple(window)
    bins = None if bins is None else tuple(bins)
    out = _native.occupancy(model, params, scenario, seed, car=car, window=window, bins=bins,
                            spacing_range=spacing_range, speed_range=speed_range,
                            min_cell=min_cell, platoon=platoon, time_col=time_col,
                            speed_cols=speed_cols, gap_cols=gap_cols,
                            position_cols=position_cols, unit=unit,
                            vehicle_length=vehicle_length, against=against,
                            against_params=against_params, against_seed=against_seed)
    return _frames.occupancy(out) if as_frame else out


@_doc("""Runs compared on common seeds against one reference (the CLI's ``compare``).

    Every run uses the same seeds (``first_seed``, ``first_seed + 1``, ...), so two runs differ
    per seed only by their parameters. Each pair of runs gets the mean per-seed RMSE
    difference (a − b) with a seeded paired bootstrap 95 % interval and a verdict
    (``a better``, ``b better``, ``tie`` when the interval holds 0), and the same on Table 1's
    measure (the RMSE of the seed-mean curves) under ``table1``.

    Parameters
    ----------
    runs : list of dict
        At least two runs, each ``{"model": id, "params": {name: value}, "label": text}``
        (``params`` and ``label`` optional; the label defaults to the CLI's
        ``MODEL:NAME=VALUE,...``).
    reference : str, os.PathLike or sequence of float, optional
        ``"paper"`` (default: the paper's merged fit), the path of a ``car,std`` CSV, or a
        curve in m/s, car 1 first.
    seeds : int, optional
        The common seeds (default 40).
    first_seed : int, optional
        The first common seed (default 1).
    scenario : dict, optional
        The platoon set-up, as in ``std_curve`` (default the paper's).
    from_car : int, optional
        1 scores cars 1..N (Table 1, the default); 2 scores cars 2..N.
    resamples : int, optional
        Bootstrap resamples of the seeds (default 2000).
    bootstrap_seed : int, optional
        Seed of the bootstrap's resampling (default 1).
    threads : int, optional
        Threads to run on; default every core.
    as_frame : bool, default False
        Return ``runs`` and ``pairs`` as pandas DataFrames (one row per run, per pair).

    Returns
    -------
    dict
        The CLI's ``compare --json`` document: ``seeds`` (``first``, ``count``),
        ``reference``, ``runs`` (``label``, ``model``, ``params``, ``rmse``, ``rmspe``,
        ``rmse_per_seed``, ...) and ``pairs`` (``a``, ``b`` run positions, ``diff_mean``,
        ``ci95``, ``verdict``, ``table1``).

    Raises
    ------
    {raises_run}{raises_frame}
    """)
def compare(runs, reference=None, *, seeds=None, first_seed=None, scenario=None, from_car=None,
            resamples=None, bootstrap_seed=None, threads=None, as_frame=False):
    if as_frame:
        _frames.pandas()
    if isinstance(reference, os.PathLike):
        reference = os.fspath(reference)
    elif reference is not None and not isinstance(reference, str):
        reference = [float(v) for v in reference]
    out = _native.compare(list(runs), reference, seeds=seeds, first_seed=first_seed,
                          scenario=scenario, from_car=from_car, resamples=resamples,
                          bootstrap_seed=bootstrap_seed, threads=threads)
    return _frames.compare(out) if as_frame else out


@_doc("""The speed field of a simulated run or an NGSIM lane (the CLI's ``field``).

    Edie's (1963) generalized definitions on a time × space grid: in each cell the distance
    the vehicles travel inside it over the time they spend in it (speed, m/s), the distance
    over the cell's area (flow, veh/s) and the time over the area (density, veh/m), so that
    flow = density × speed in every cell. Each vehicle's path is piecewise linear between its
    samples (a simulated run's at the model's step) and clipped exactly to each cell.

    Parameters
    ----------
    model : str, optional
        A simulated run: the model id (``models()``).
    params : dict, optional
        Simulated: parameter overrides.
    scenario : dict, optional
        Simulated: the scenario (see ``simulate``).
    seed : int, default 1
        Simulated: the run's seed.
    interval : float, optional
        Simulated: record the paths every ``interval`` s, a whole number of the model's steps
        (default the model's step, which makes the field exact).
    cell : (float, float), optional
        The cell (DT s, DX m), each above 0; default 10 s × 100 m, widened in 1-2-5 steps to
        at most 200 cells along an axis.
    window : (float, float), optional
        The grid's time window, s; default the whole run or the lane's period.
    space : (float, float), optional
        The grid's space window, m; default the positions the paths take in the time window,
        widened to whole cells.
    ngsim : str or os.PathLike, optional
        Instead of ``model``: an NGSIM file (original text or data-portal CSV).
    location : str, optional
        NGSIM: the location, needed when the file holds several.
    lane : int, optional
        NGSIM: the lane (Lane_ID); default the period's leftmost.
    period : int, default 1
        NGSIM: the period, numbered from 1 within the location.
    as_frame : bool, default False
        Also give ``cells``, a pandas DataFrame with one row per cell (time cell outer):
        ``t_start``, ``t_end`` (s), ``x_start``, ``x_end`` (m), ``speed``, ``flow``,
        ``density`` (NaN where no vehicle was), as the CLI's ``--out`` CSV.

    Returns
    -------
    dict
        The CLI's ``field --json`` bit for bit: numpy ``t_edges`` (s) and ``x_edges`` (m),
        ``cell``, numpy ``speed`` (m/s), ``flow`` (veh/s) and ``density`` (veh/m) arrays
        [time cell, space cell] with NaN for the JSON's null (no vehicle), ``occupied``,
        ``units`` (with ``display`` factors to km/h, veh/h, veh/km) and ``source``.

    Raises
    ------
    {raises_run}
        The core names ``cell``, ``window``, ``space``, ``interval``, ``location``,
        ``period`` or ``lane``; a grid past the cells limit says so
        (``platoon_lab.set_limits({"field-cells": N})``).{raises_frame}
    """)
def field(model=None, params=None, scenario=None, seed=1, *, interval=None, cell=None,
          window=None, space=None, ngsim=None, location=None, lane=None, period=1,
          as_frame=False):
    if as_frame:
        _frames.pandas()
    if ngsim is not None:
        ngsim = os.fspath(ngsim)
    cell = None if cell is None else tuple(cell)
    window = None if window is None else tuple(window)
    space = None if space is None else tuple(space)
    out = _native.field(model, params, scenario, seed, interval=interval, cell=cell,
                        window=window, space=space, ngsim=ngsim, location=location, lane=lane,
                        period=period)
    return _frames.field(out) if as_frame else out
