"""motionkit: movement recordings into smoothed derivatives, model fits, invariants and
Fitts' law statistics (docs/python.md).

The same C++ library as the ``motionkit`` command line: the numbers are the command's to the
last bit. Arrays are numpy float64 (N samples × d coordinates, times in s, positions in the
trial's unit); tables are pandas DataFrames. Errors are ``motionkit.Error`` and its
subclasses: ``InputError`` and ``OptionError`` (both ``ValueError``) and ``IoError``
(``OSError``), with the library's message.
"""

import os
import shutil
import subprocess
import warnings

import numpy as np
import pandas as pd

from . import _motionkit
from ._motionkit import Error, InputError, IoError, OptionError, Trial
from ._tables import summary_integers, to_frame

__version__ = _motionkit.__version__

__all__ = [
    "Error", "InputError", "OptionError", "IoError", "Trial", "Study", "Smoothed", "Results",
    "Analysis", "read", "from_arrays", "smooth", "segment", "fit", "fit_minimum_jerk", "fit_macc",
    "fit_submovements", "invariants", "analyse", "fitts_movements", "fitts", "FittsStatistics", "run",
    "open_results",
]


def _trial_events(self):
    """The trial's events (C3D EVENT parameters, a BIDS events.tsv): a DataFrame of t (s, the
    trial's clock), duration (s) and label; assign a DataFrame with those columns or a list
    of (t, duration, label) to change them."""
    return pd.DataFrame(self._events, columns=["t", "duration", "label"]).astype(
        {"t": "float64", "duration": "float64", "label": object})


def _set_trial_events(self, events):
    if hasattr(events, "columns"):
        events = zip(events["t"], events["duration"], events["label"])
    self._events = [(float(t), float(d), str(label)) for t, d, label in events]


Trial.events = property(_trial_events, _set_trial_events)


class Study(list):
    """The trials read from one or more inputs (a list of ``Trial``), with ``failures``: the
    trials that could not be read, each a dict (source_file, subject, trial, message), and, when
    read with a trial sheet, ``sheet``: its ``trials_without_row`` (labels) and ``unused_rows``
    (line numbers)."""

    def __init__(self, trials, failures, sheet=None):
        super().__init__(trials)
        self.failures = failures
        self.sheet = sheet

    def subjects(self):
        """Subject ids in first-seen order."""
        return list(dict.fromkeys(t.subject for t in self))

    def __repr__(self):
        return f"<motionkit.Study: {len(self)} trials of {len(self.subjects())} subjects, {len(self.failures)} failed>"


def read(*paths, columns=None, subject="subject", unit="", to_unit="", time_unit="", markers=None,
         mat_variable="", mat_orientation="auto", rate_hz=0.0, start_time=0.0, invalid_when=None,
         derive=None, derive_only=False, scale=0.0, trials=None, analog=None):
    """Read trials from files or folders, in any format the command line reads: CSV/TSV, TRC,
    C3D, MATLAB .mat, SVC pen-tablet files and motionkit HDF5 results (the format from the file's first bytes, else
    its extension). A folder stands for the files in it.

    columns: role → column name for CSV (roles t, x, y, z, trial, subject), a dict or the
        command line's "t=time,x=px,y=py".
    subject: the subject id of trials whose file names none.
    unit: the position unit of CSV/.mat (which state none; default m); for TRC/C3D it
        overrides the file's, for SVC the one its time unit implies ("device" with ms, "mm"
        with s). to_unit: convert lengths to m, cm or mm.
    time_unit: "s" or "ms" (CSV/.mat/SVC times); "" = s for CSV/.mat, detected from the time
        steps for SVC (docs/formats.md).
    scale: SVC positions in device units: device units per mm (> 0); positions are divided by
        it and read in mm. 0 = not given.
    markers: TRC/C3D markers (or CSV marker column groups) to read (default all, one trial each).
    analog: C3D analog channels (ANALOG:LABELS; a list, or "all") to read as the trials'
        channels, at their own rate (docs/formats.md, C3D).
    mat_variable, mat_orientation ("auto", "rows", "columns"): which .mat matrix, and how.
    rate_hz, start_time: for inputs without times, sample i at start_time + i / rate_hz s.
    invalid_when: "COLUMN[=VALUE]" (or a list of them): CSV samples marked unreliable.
    derive: "NAME=distance(A,B)", "NAME=relative(A,B)" or "NAME=centroid(A,B,...)" (or a list
        of them): a trial "<recording>_NAME" formed from the markers of each recording (TRC/C3D
        markers, CSV marker columns such as columns="t=time,index.x=ix,index.y=iy,thumb.x=tx,
        thumb.y=ty"; docs/formats.md). derive_only: keep only the derived trials.
    trials: a trial sheet (CSV with columns trial, optional subject, and any others such as
        target_width, amplitude, condition, target_x, hit_t; docs/cli.md --trials) whose rows
        become the matching trials' metadata. Trials without a row and rows matching no trial
        are listed in the Study's ``sheet`` and warned about (as the commands do).

    Returns a Study (a list of Trial, with .failures). Raises InputError for a file that
    cannot be read at all; a bad trial is listed in .failures and the others are kept.
    """
    if not paths:
        raise TypeError("read() needs at least one path")
    options = dict(columns=columns, subject=subject, unit=unit, to_unit=to_unit, time_unit=time_unit,
                   markers=markers, mat_variable=mat_variable, mat_orientation=mat_orientation,
                   rate_hz=rate_hz, start_time=start_time, invalid_when=invalid_when, derive=derive,
                   derive_only=derive_only, scale=scale, analog=analog)
    sheet_path = "" if trials is None else os.fspath(trials)
    read_trials, sampling, failures, sheet = _motionkit._read([os.fspath(p) for p in paths], options, sheet_path)
    for trial, decided in zip(read_trials, sampling):
        trial.file_sampling = decided  # the file's sampling, as the commands decide it (see smooth)
    study = Study(read_trials, failures)
    if sheet_path:
        study.sheet = sheet
        if sheet["trials_without_row"]:
            warnings.warn(f"{sheet_path}: no row for {len(sheet['trials_without_row'])} trials "
                          f"({', '.join(sheet['trials_without_row'][:3])}); they have no sheet metadata")
        if sheet["unused_rows"]:
            warnings.warn(f"{sheet_path}: {len(sheet['unused_rows'])} rows match no read trial "
                          f"(lines {', '.join(map(str, sheet['unused_rows'][:5]))})")
    return study


def from_arrays(t, positions, *, subject="subject", id="1", unit="m", metadata=None, invalid=None):
    """A Trial from arrays: t (s, [N], strictly increasing) and positions (N × d, d = 1–3, or
    [N] for one coordinate; NaN marks a missing sample). Raises InputError naming the rule an
    array breaks."""
    trial = Trial()
    trial.subject = subject
    trial.id = str(id)
    trial.unit = unit
    trial.t = np.asarray(t, dtype=float)
    trial.positions = np.asarray(positions, dtype=float)
    if invalid is not None:
        trial.invalid = np.asarray(invalid, dtype=np.uint8)
    if metadata:
        trial.metadata = dict(metadata)
    trial.source_file = "<arrays>"
    trial.validate()
    return trial


_DERIVATIVES = ("position", "velocity", "acceleration", "jerk", "snap", "crackle")


class Smoothed:
    """A smoothed trajectory: ``t`` (s) and ``position`` … ``crackle`` (N × d, unit/s^k), their
    posterior SDs ``position_sd`` … (with bands=True; None otherwise), ``support`` (per sample:
    0 none — the outputs are NaN —, 1 observed, 2 a bridged gap), ``lam`` and ``cutoff_hz`` per
    derivative order (JA: λ in 1/s and λ/2π in Hz), ``method``, ``lambda_mode``, ``dof``,
    ``noise_sd`` (the trial's unit), ``segments`` ((first, last, start_t, stop_t, observed)
    of each stretch fitted on its own) and ``parameters`` (every option that shaped it)."""

    def __init__(self, result):
        for name in _DERIVATIVES:
            setattr(self, name, result[name])
            setattr(self, name + "_sd", result.get(name + "_sd"))
        for name in ("t", "support", "method", "lambda_mode", "lam", "cutoff_hz", "dof", "noise_sd",
                     "gaps", "unsupported", "segments", "parameters"):
            setattr(self, name, result[name])
        self.quality = result.get("quality")

    def derivative(self, order):
        """Derivative `order` (0 = position … 5 = crackle), N × d."""
        return getattr(self, _DERIVATIVES[order])

    def __repr__(self):
        lam = ", ".join(f"{v:.4g}" for v in self.lam)
        return f"<motionkit.Smoothed {self.method}: {self.position.shape[0]} samples, λ per order [{lam}] 1/s>"


def _trial_of(t, x, unit="m"):
    if isinstance(t, Trial):
        if x is not None:
            raise TypeError("give a Trial or (t, x), not both")
        return t
    if x is None:
        raise TypeError("give a Trial or the arrays t and x")
    return from_arrays(t, x, unit=unit)


def _sampling(trial, sampling):
    """"auto" resolved as the commands resolve it: by the trial's file (read()), else per trial."""
    if sampling == "auto":
        return getattr(trial, "file_sampling", "auto")
    return sampling


def smooth(t, x=None, *, method="ja", lam="auto", boundary="corrected", bands=False, noise_sd=0.0,
           resample_hz=0.0, max_cutoff_hz=0.0, max_gap=0.2, fir_taps=25, fir_cutoff_hz=2.0,
           fir_window="hamming", butterworth_order=4, butterworth_cutoff_hz=6.0, dual_pass_correction=False,
           savgol_window_s=0.1, savgol_window_samples=0, savgol_poly=5, artefacts=True, max_acceleration=200.0,
           noise_factor=8.0, max_burst=3, sampling="auto", event_rate_hz=0.0):
    """Smooth a trajectory and differentiate it to the 5th order, as ``motionkit denoise``:
    first the data quality step (docs/data-quality.md: invalid and held samples, spikes and
    jumps removed; an event-driven recording resampled), then the smoother.

    t, x: sample times (s, [N]) and positions (N × d or [N]); or a Trial as t.
    method: "ja" (the jerk-accuracy smoother, docs/smoothing.md), "fir", "butterworth" or
        "savgol" (the baselines; they need even sampling and no gaps).
    lam: JA's λ in 1/s, or a rule: "auto" (one λ per derivative order), "gcv", "ml",
        "discrepancy".
    boundary: "corrected" (free ends without their bias), "free" or "rest".
    bands: posterior standard deviations for every order.
    noise_sd: the per-sample noise SD in the trial's unit (0: estimated).
    resample_hz: > 0 evaluates on an even grid at this rate.
    max_cutoff_hz: the largest cutoff λ/2π (Hz) the automatic λ may choose (0: 0.45 × rate).
    max_gap: gaps up to this many seconds are bridged; a longer gap starts a new segment.
    fir_*, butterworth_*, dual_pass_correction, savgol_*: the baselines' settings.
    artefacts, max_acceleration (m/s²), noise_factor, max_burst: the artefact test;
    sampling: "auto" (as the file's trials look, for a trial from read(); else as this
        trial looks), "regular" or "events"; event_rate_hz: the events' grid (0: 1 / the
        median step).

    Returns a Smoothed (with .quality, the quality step's counts). Raises InputError (bad
    arrays) or OptionError (bad options).
    """
    trial = _trial_of(t, x)
    options = dict(method=method, lam=lam, boundary=boundary, bands=bands, noise_sd=noise_sd,
                   resample_hz=resample_hz, max_cutoff_hz=max_cutoff_hz, max_gap=max_gap, fir_taps=fir_taps,
                   fir_cutoff_hz=fir_cutoff_hz, fir_window=fir_window, butterworth_order=butterworth_order,
                   butterworth_cutoff_hz=butterworth_cutoff_hz, dual_pass_correction=dual_pass_correction,
                   savgol_window_s=savgol_window_s, savgol_window_samples=savgol_window_samples,
                   savgol_poly=savgol_poly, artefacts=artefacts, max_acceleration=max_acceleration,
                   noise_factor=noise_factor, max_burst=max_burst, sampling=_sampling(trial, sampling),
                   event_rate_hz=event_rate_hz)
    return Smoothed(_motionkit._smooth(trial, options))


class Results:
    """A motionkit HDF5 results file (docs/hdf5-schema.md), read on demand.

    ``trials`` (a Study of the trials' raw samples), ``table("summary/movements")``,
    ``trial_table(trial, "fits/minjerk")``, ``kinematics(trial)`` (the smooth/ group as a dict
    of arrays), ``flags(trial, "quality/flags")``, ``contents`` (what each trial holds) and
    ``command_line``. Tables are DataFrames; a missing table is None.
    """

    def __init__(self, path):
        self.path = os.fspath(path)
        self.contents = _motionkit._inspect_results(self.path)
        self.command_line = self.contents["command_line"]
        self._trials = None

    @property
    def trials(self):
        if self._trials is None:
            self._trials = read(self.path)
        return self._trials

    def trial(self, subject, id):
        """The trial `id` of `subject`. Raises KeyError when absent."""
        for t in self.trials:
            if t.subject == subject and t.id == str(id):
                return t
        raise KeyError(f"{self.path}: no trial {subject}/{id}")

    def table(self, path="summary/movements"):
        """The table at `path` (e.g. "summary/movements", "summary/trials") as a DataFrame;
        the /summary count and flag columns as nullable Int64 (float64 with NaN in the file)."""
        return summary_integers(path, to_frame(_motionkit._read_table(self.path, path)))

    def subject_table(self, subject, relative="fitts"):
        return to_frame(_motionkit._read_subject_table(self.path, subject, relative))

    def trial_table(self, trial, relative="movements"):
        return to_frame(_motionkit._read_trial_table(self.path, trial, relative))

    def kinematics(self, trial, group="smooth"):
        return _motionkit._read_trial_kinematics(self.path, trial, group)

    def flags(self, trial, relative="quality/flags"):
        return _motionkit._read_trial_flags(self.path, trial, relative)

    def __repr__(self):
        return f"<motionkit.Results {self.path}: {len(self.contents['trials'])} trials>"


def open_results(path):
    """Open a motionkit results file (``motionkit run`` / ``denoise`` / … output) for reading."""
    return Results(path)


class Analysis:
    """One trial through every stage, as ``motionkit run`` analyses it: ``quality`` (the data
    quality step's counts), ``smoothed`` (a Smoothed), ``movements``, ``minjerk``, ``macc``,
    ``submovements`` and ``invariants`` (DataFrames, one row per movement, or per
    submovement; the columns of docs/hdf5-schema.md), ``segmentation`` (rejected and merged
    candidates) and ``warnings`` (what a stage could not compute for a movement)."""

    def __init__(self, result):
        self.quality = result.get("quality")
        self.smoothed = Smoothed(result["smoothed"]) if "smoothed" in result else None
        self.segmentation = result.get("segmentation")
        for name in ("movements", "minjerk", "macc", "submovements", "invariants"):
            setattr(self, name, to_frame(result.get(name)))  # None when not computed
        self.warnings = result["warnings"]

    def __repr__(self):
        return f"<motionkit.Analysis: {len(self.movements)} movements>"


def _describe(defaults):
    return "\n".join(f"        {k} = {v!r}" for k, v in defaults.items())


def analyse(trial, *, movements=None, smoothed=None, **options):
    """Analyse one trial: data quality step, smoothing, segmentation, the minimum-jerk, MACC
    and submovement fits of every movement and its invariants (motionkit/pipeline.hpp).

    trial: a Trial (read(), from_arrays()).
    options (keywords; their defaults are the library's, listed below):
      smoothing: those of smooth(), with movement analysis' defaults (free ends, automatic λ
        capped at max_cutoff_hz = 12 Hz);
      data quality: artefacts, max_acceleration (m/s²), noise_factor, max_burst, sampling
        ("auto": as the file's trials look, for a trial from read(); "regular"; "events"),
        event_rate_hz;
      segmentation: segment_method ("speed", "macc", "trial": the window from the trial's
        metadata start_t, stop_t; "pen": each pen-down stroke; "events:START,END": from each
        event START to the next END, e.g. C3D events; not given: "pen" for a trial with a
        pen_status channel (SVC), else "speed"), threshold (fraction of the peak speed), hysteresis,
        min_duration (s), min_rest (s), min_peak_speed (m/s) and min_amplitude (m) —
        converted to the trial's unit as on the command line —, max_deviation (rad);
      fits: models (a list of "minjerk", "macc", "submovements"), fit_data ("raw" or
        "smooth"), margin (s), loss, loss_scale, macc_data ("position", "speed"),
        macc_window ("half", "full"), macc_fit_timing, min_r2, max_submovements,
        min_submovement_fraction, threads;
      invariants: middle_fraction, invariants_ends, invariants_lambda, lambda_factor,
        metrics_smoothing.
    smoothed: a trajectory computed elsewhere instead of the pipeline's smoothing — a Smoothed
      (smooth(trial, ...)) or a dict of arrays t (s) and position … crackle (N × d, the
      trial's unit / s^k), on any time grid; the data quality step still runs for the samples
      the fits see.
    movements: movements found elsewhere instead of the segmentation — a DataFrame with
      onset_t and offset_t columns (s; e.g. segment()'s, or a hand-made table) or a sequence
      of (onset_t, offset_t) pairs; each window is described from the trajectory (peak speed,
      amplitude, path length; method "given"), cut to the supported stretch it overlaps most,
      and a window over none is counted in ``segmentation["rejected_unsupported"]``.

    Returns an Analysis. Raises OptionError for an unknown or bad option, InputError for data
    a stage cannot use.

    Defaults:
"""
    return _stages(trial, options, "all", movements, smoothed)


def _windows(movements):
    """[(onset_t, offset_t), ...] from a movements DataFrame (its onset_t and offset_t columns)
    or a sequence of pairs."""
    if movements is None:
        return None
    if hasattr(movements, "columns"):
        missing = {"onset_t", "offset_t"} - set(movements.columns)
        if missing:
            raise OptionError(f"movements: the table has no column {', '.join(sorted(missing))}; "
                              "it needs onset_t and offset_t (s)")
        pairs = zip(movements["onset_t"], movements["offset_t"])
    else:
        pairs = movements
    out = []
    for i, pair in enumerate(pairs):
        try:
            onset, offset = (float(v) for v in pair)
        except (TypeError, ValueError):
            raise OptionError(f"movements[{i}] = {pair!r}: must be a pair (onset_t, offset_t) of numbers (s)") from None
        out.append((onset, offset))
    return out


def _trajectory(smoothed):
    """The arrays of a Smoothed (or a dict with t and position … crackle) for the library."""
    if smoothed is None:
        return None
    if isinstance(smoothed, Smoothed):
        return {name: getattr(smoothed, name) for name in ("t",) + _DERIVATIVES}
    if isinstance(smoothed, dict):
        return smoothed
    raise OptionError(f"smoothed = {type(smoothed).__name__}: must be a Smoothed (smooth()) or a dict of arrays "
                      "t, position … crackle")


def _stages(trial, options, until, movements=None, smoothed=None):
    if not isinstance(trial, Trial):
        raise TypeError("a Trial is needed (see read() and from_arrays())")
    options["sampling"] = _sampling(trial, options.get("sampling", "auto"))
    return Analysis(_motionkit._analyse(trial, options, until, _windows(movements), _trajectory(smoothed)))


def segment(trial, *, smoothed=None, **options):
    """The trial's movements (a DataFrame: index, onset_t, offset_t, peak_speed_t, peak_speed,
    amplitude, path_length, duration, method, truncated; s and the trial's unit) after the data
    quality step and the movement-analysis smoothing. Keywords as analyse()'s; the rejected and
    merged candidates are in the frame's ``attrs["segmentation"]``.
    smoothed: as for analyse()."""
    a = _stages(trial, options, "segment", smoothed=smoothed)
    a.movements.attrs["segmentation"] = a.segmentation
    return a.movements


def fit(trial, *, movements=None, smoothed=None, **options):
    """Smoothing, segmentation and the model fits of every movement (``models``: any of
    "minjerk", "macc", "submovements"; all by default): an Analysis with movements, minjerk,
    macc and submovements (no invariants). Keywords as analyse()'s, movements and smoothed
    too."""
    return _stages(trial, options, "fit", movements, smoothed)


def fit_minimum_jerk(trial, *, movements=None, smoothed=None, **options):
    """The minimum-jerk fit of each movement (docs/fitting.md): a DataFrame of the fits/minjerk
    columns (t0, T, their SEs, start and end positions, rmse, r2, valid, reason, …). Keywords as
    analyse()'s, movements and smoothed too."""
    return fit(trial, movements=movements, smoothed=smoothed, **options, models=["minjerk"]).minjerk


def fit_macc(trial, *, movements=None, smoothed=None, **options):
    """The MACC fit of each movement (fits/macc columns: L, T, t0, u_max, u_norm, t1, t2, c0,
    vmax_pred, …, r2, valid). Keywords as analyse()'s, movements and smoothed too."""
    return fit(trial, movements=movements, smoothed=smoothed, **options, models=["macc"]).macc


def fit_submovements(trial, *, movements=None, smoothed=None, **options):
    """The submovement decomposition of each movement (fits/submovements: one row per
    submovement, with K chosen by BIC). Keywords as analyse()'s, movements and smoothed too."""
    return fit(trial, movements=movements, smoothed=smoothed, **options, models=["submovements"]).submovements


def invariants(trial, *, movements=None, smoothed=None, **options):
    """Each movement's constants of motion and duration predictions, SPARC and LDLJ
    (docs/invariants.md; the invariants columns). Keywords as analyse()'s, movements and
    smoothed too."""
    return analyse(trial, movements=movements, smoothed=smoothed, **options).invariants


def _as_trials(data):
    if isinstance(data, Trial):
        return [data]
    trials = list(data)
    if not all(isinstance(t, Trial) for t in trials):
        raise TypeError("Trials are needed (a Trial, a Study or a list of Trial; see read())")
    return trials


def fitts_movements(trials, *, mt="fit", mt_from="movement", by=None, threads=0, **options):
    """The aimed movement of each trial that has a ``target_width`` (metadata, e.g. from a trial
    sheet: read(..., trials=SHEET)), as ``motionkit run`` and ``motionkit fitts`` take it: each
    trial analysed as analyse() does (same keywords, ``options``), then its main movement (the
    largest amplitude) with

    mt: the movement time, s: "fit" (the minimum-jerk fit's T), "threshold" (offset − onset) or
        "column:NAME" (metadata time NAME, s, minus mt_from);
    mt_from: for mt "column:NAME": "movement" (the movement's onset), "trial" (t = 0) or
        "column:NAME";
    by: metadata columns grouping the trials (a list or "a,b"); a row's group is their values
        joined by ",";
    threads: trials analysed at once (0 = all cores; the result does not depend on it).

    The width W (metadata target_width), nominal amplitude (amplitude), condition (condition,
    else A<amplitude>_W<width>), hit (hit), start, target and endpoint (start_x…, target_x…,
    end_x…; else the fit's or movement's start and end) come from the metadata; lengths are in
    the trial's unit.

    Returns a DataFrame, one row per movement: subject, trial, MT, A, A_nominal, W, condition,
    group, endpoint, hit (int: 1, 0, −1 unknown), start_x… target_x… end_x… (per axis), A2, A3,
    D3. ``attrs["failures"]`` lists the trials whose analysis or Fitts movement failed (dicts:
    subject, trial, stage, message), ``attrs["skipped"]`` those without target_width or without
    a movement.
    """
    trials = _as_trials(trials)
    if isinstance(by, str):
        by = [b for b in by.split(",")]
    sampling = [_sampling(t, options.get("sampling", "auto")) for t in trials]
    options.pop("sampling", None)
    table, failures, skipped = _motionkit._fitts_movements(trials, sampling, options, mt, mt_from,
                                                            list(by or []), threads)
    frame = to_frame(table)
    frame.attrs["failures"] = failures
    frame.attrs["skipped"] = skipped
    frame.attrs["mt"] = mt
    frame.attrs["mt_from"] = mt_from
    return frame


class FittsStatistics:
    """Per-subject Fitts'-law statistics (docs/fitts.md), as ``motionkit run`` writes them:
    ``fits`` (the /summary/fitts columns: subject, model, group, id, on, a, b, a_se, b_se, r2,
    n, theory, mt), ``conditions`` (/summary/fitts_conditions: subject, group, condition, A, W,
    ID, Ae, We, IDe, MT, MT_sd, throughput, n, misses, error_rate, endpoint), ``subjects``
    (subject, We, throughput in bits/s), ``movements`` (the input rows) and ``failures``
    (trials or subjects without statistics: dicts subject, trial, stage, message)."""

    def __init__(self, fits, conditions, subjects, movements, failures):
        self.fits = fits
        self.conditions = conditions
        self.subjects = subjects
        self.movements = movements
        self.failures = failures

    def __repr__(self):
        return f"<motionkit.FittsStatistics: {len(self.subjects)} subjects, {len(self.movements)} movements>"


def _mt_definition(mt, mt_from):
    if mt == "fit":
        return "fit: minimum-jerk T"
    if mt == "threshold":
        return "threshold: movement offset - onset"
    origin = {"movement": "movement onset", "trial": "trial start (t = 0)"}.get(mt_from, mt_from)
    return f"{mt} - {origin}"


def fitts(data, *, id="effective", fit_on="means", deviation="univariate", misses="include", mt="fit",
          mt_from="movement", by=None, threads=0, **options):
    """Fitts'-law statistics per subject: ISO 9241-9 effective measures per condition, the
    Shannon, Fitts and square-root regressions of MT on the index of difficulty (per group and
    pooled), throughput and the Table 1 rules (formulas.md §4).

    data: trials (a Trial, a Study or a list; analysed by fitts_movements() with mt, mt_from,
        by, threads and analyse()'s ``options``), or a DataFrame of movements with the columns
        of fitts_movements() (at least MT and W; subject, trial, A, A_nominal, condition, group,
        hit, start_x…/target_x…/end_x…, A2, A3, D3 when known) — e.g. from your own table.
    id: "effective" (IDe = log2(Ae/We + 1)) or "nominal" (log2(A/W + 1)).
    fit_on: "means" (one point per condition) or "trials".
    deviation: "univariate" (SD of the endpoints along the task axis) or "bivariate".
    misses: "include" (ISO 9241-9) or "exclude" (left out of Ae, We, MT and n).

    Returns FittsStatistics; with trials as data, equal to ``motionkit run``'s /summary/fitts and
    /summary/fitts_conditions for the same inputs and options. A subject with fewer than 3
    movements (or no effective width under id "effective") has no statistics and is listed in
    ``failures``.
    """
    import pandas as pd
    if isinstance(data, pd.DataFrame):
        movements = data
        failures = []
        definition = _mt_definition(movements.attrs.get("mt", mt), movements.attrs.get("mt_from", mt_from))
    else:
        movements = fitts_movements(data, mt=mt, mt_from=mt_from, by=by, threads=threads, **options)
        failures = list(movements.attrs["failures"])
        definition = _mt_definition(mt, mt_from)
    if "MT" not in movements or "W" not in movements:
        raise InputError("fitts: the movements need columns MT (s) and W (the target width)")
    columns = {}
    for name in movements.columns:
        column = movements[name]
        columns[name] = [str(v) for v in column] if column.dtype == object else column.to_numpy(dtype=float)
    per_subject = _motionkit._fitts_statistics(columns, id, fit_on, deviation, misses)
    fits, conditions, subjects = [], [], []
    for s in per_subject:
        if "message" in s:
            failures.append(dict(subject=s["subject"], trial="", stage="fitts", message=s["message"]))
            continue
        f = to_frame(s["fits"])
        f.insert(0, "subject", s["subject"])
        f["mt"] = definition
        fits.append(f)
        c = to_frame(s["conditions"])
        c.insert(0, "subject", s["subject"])
        conditions.append(c)
        subjects.append(dict(subject=s["subject"], We=s["We"], throughput=s["throughput"]))
    join = lambda frames: pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()
    return FittsStatistics(join(fits), join(conditions), pd.DataFrame(subjects, columns=["subject", "We", "throughput"]),
                           movements, failures)


if analyse.__doc__:  # None under python -OO
    analyse.__doc__ += _describe(_motionkit._pipeline_defaults())


def _binary():
    candidates = [os.environ.get("MOTIONKIT_BINARY"),
                  os.path.join(os.path.dirname(__file__), "..", "..", "bin", "motionkit"),
                  os.path.join(os.path.dirname(__file__), "..", "..", "..", "..", "bin", "motionkit"),
                  shutil.which("motionkit")]
    for c in candidates:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return os.path.abspath(c)
    raise Error("the motionkit command was not found (set MOTIONKIT_BINARY, or put it on PATH)")


def run(inputs, output, **flags):
    """Run ``motionkit run INPUTS -o OUTPUT`` with the command line's flags as keywords
    (``max_cutoff=8`` → ``--max-cutoff 8``; True → a bare flag; a list → the flag repeated).
    The output file is the command's; returns it opened (a Results). Raises InputError
    (exit status 2: bad input or options) or Error (any other failure) with the command's
    message."""
    if isinstance(inputs, (str, os.PathLike)):
        inputs = [inputs]
    args = [_binary(), "run", *[os.fspath(p) for p in inputs], "-o", os.fspath(output)]
    for key, value in flags.items():
        flag = "--" + key.replace("_", "-")
        if value is True:
            args.append(flag)
        elif value is False or value is None:
            continue
        elif isinstance(value, dict):
            args += [flag, ",".join(f"{k}={v}" for k, v in value.items())]
        elif isinstance(value, (list, tuple)):
            for v in value:
                args += [flag, str(v)]
        else:
            args += [flag, str(value)]
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        lines = [line for line in r.stderr.strip().splitlines() if line.strip()]
        message = lines[-1] if lines else f"motionkit run exited with status {r.returncode}"
        raise (InputError if r.returncode == 2 else Error)(message)
    return Results(output)
