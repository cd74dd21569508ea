"""smooth(): the command line's numbers, dtypes and shapes, defaults, threads."""

import concurrent.futures
import inspect
import threading
import time

import numpy as np
import pytest

import motionkit as mk


def reach(n=400, rate=200.0, noise=0.0005, seed=1):
    t = np.arange(n) / rate
    tau = np.clip((t - 0.3) / 1.0, 0, 1)
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    rng = np.random.default_rng(seed)
    x = np.column_stack([0.3 * s, 0.1 * s]) + noise * rng.standard_normal((n, 2))
    return t, x


def test_defaults_are_the_libraries():
    defaults = mk._motionkit._smoothing_defaults()
    signature = inspect.signature(mk.smooth)
    for name, value in defaults.items():
        assert signature.parameters[name].default == value, name


def test_shapes_dtypes_and_orders():
    t, x = reach()
    s = mk.smooth(t, x, bands=True)
    for order in range(6):
        d = s.derivative(order)
        assert d.shape == x.shape and d.dtype == np.float64
        assert s.derivative(order) is getattr(s, mk._DERIVATIVES[order])
        assert getattr(s, mk._DERIVATIVES[order] + "_sd").shape == x.shape
    assert len(s.lam) == 6 and s.lambda_mode == "auto"
    assert s.support.dtype == np.uint8 and (s.support == 1).all()
    # The minimum-jerk reach: velocity peaks near 1.875 L/T in the middle of the movement.
    speed = np.linalg.norm(s.velocity, axis=1)
    L = np.hypot(0.3, 0.1)
    assert abs(speed.max() / (1.875 * L) - 1) < 0.02
    fixed = mk.smooth(t, x, lam=40.0)
    assert fixed.lambda_mode == "fixed" and fixed.lam == [40.0] * 6
    no_bands = mk.smooth(t, x)
    assert no_bands.velocity_sd is None


def test_equal_to_the_command_line(tmp_path, cli):
    csv = tmp_path / "reach.csv"
    cli("generate", "reach", "--trials", 2, "--seed", 5, "-o", csv)
    out = tmp_path / "denoised.h5"
    cli("denoise", csv, "-o", out)
    results = mk.open_results(out)
    for trial in mk.read(csv):
        stored = results.kinematics(trial)
        mine = mk.smooth(trial)
        for name in mk._DERIVATIVES:
            np.testing.assert_array_equal(mine.derivative(mk._DERIVATIVES.index(name)), stored[name], err_msg=name)


RTG = dict(columns="t=globalTime,x=indexXraw,y=indexYraw,z=indexZraw,trial=trialN,subject=subjName",
           time_unit="ms", unit="mm", invalid_when="fingersOccluded=1")
RTG_FLAGS = ["--columns", RTG["columns"], "--time-unit", "ms", "--unit", "mm", "--invalid-when", "fingersOccluded=1"]


def test_equal_to_the_command_line_on_a_real_recording(tmp_path, cli, datasets):
    # Occluded, held and jumping samples: the quality step runs before the smoother, as in denoise.
    path = f"{datasets}/kinesis_reach_to_grasp/rtgData.txt"
    out = tmp_path / "rtg.h5"
    cli("denoise", path, *RTG_FLAGS, "-o", out)
    results = mk.open_results(out)
    study = mk.read(path, **RTG)
    cleaned = 0
    for trial in study[:12]:
        stored = results.kinematics(trial)
        mine = mk.smooth(trial)
        cleaned += mine.quality["held"] + mine.quality["invalid"] + mine.quality["spikes"] > 0
        for order, name in enumerate(mk._DERIVATIVES):
            np.testing.assert_array_equal(mine.derivative(order), stored[name], err_msg=f"{trial.label} {name}")
    assert cleaned > 0  # the comparison covers trials the quality step changed


def test_baselines_and_option_errors():
    t, x = reach()
    for method in ("fir", "butterworth", "savgol"):
        s = mk.smooth(t, x, method=method)
        assert s.method == method and np.isfinite(s.velocity).all()
    with pytest.raises(mk.OptionError, match="boundary"):
        mk.smooth(t, x, boundary="sideways")
    with pytest.raises(mk.InputError, match="rows"):
        mk.smooth(t, x[:-1])
    with pytest.raises(mk.OptionError, match=r"smooth: bands = 'yes': must be of type bool"):
        mk.smooth(t, x, bands="yes")
    with pytest.raises(mk.OptionError, match=r"lam = \[1, 2\]: must be of type float or str"):
        mk.smooth(t, x, lam=[1, 2])
    uneven = t.copy()
    uneven[10] += 0.002
    with pytest.raises(mk.InputError, match="even"):
        mk.smooth(uneven, x, method="fir")


def test_the_gil_is_released_while_smoothing():
    # While another thread smooths (one long C++ call), this thread keeps running Python: with
    # the GIL held it could not count at all until the call returned. (The speed-up on two
    # cores is measured in bench/python_bench.py, not here.)
    t, x = reach(n=200000, rate=1000.0)
    done = threading.Event()
    counted = []

    def work():
        mk.smooth(t, x)
        done.set()

    worker = threading.Thread(target=work)
    n = 0
    worker.start()
    time.sleep(0.01)
    while not done.is_set():
        n += 1
    worker.join()
    counted.append(n)
    assert n > 1000, n
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        results = list(pool.map(lambda seed: mk.smooth(*reach(seed=seed)), range(4)))
    assert [r.lambda_mode for r in results] == ["auto"] * 4
