"""Python bindings: version, numpy in and out, errors, progress, Ctrl-C,
and identical outputs to the flapfsi command."""
import os
import re
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

import flapfsi
from flapfsi import kinematics as kin

from conftest import SOURCE_DIR


def test_version_matches_the_cpp_library():
    cmake = (SOURCE_DIR / "CMakeLists.txt").read_text()
    expected = re.search(r"project\(flapfsi VERSION ([0-9.]+)", cmake).group(1)
    assert flapfsi.__version__ == expected == flapfsi._core.version()


def test_fourier_series_arrays_in_and_out():
    s = kin.FourierSeries(0.1, np.array([0.5, 0.2]), np.array([0.0, -0.3]), "test")
    tau = np.linspace(0.0, 1.0, 101)
    v, d1, d2 = s.evaluate(tau)
    exact = 0.1 + 0.5 * np.cos(2 * np.pi * tau) + 0.2 * np.cos(4 * np.pi * tau) - 0.3 * np.sin(4 * np.pi * tau)
    assert v.dtype == np.float64 and v.shape == (101,)
    np.testing.assert_allclose(v, exact, atol=1e-14)
    d1_exact = (-0.5 * 2 * np.pi * np.sin(2 * np.pi * tau) - 0.2 * 4 * np.pi * np.sin(4 * np.pi * tau)
                - 0.3 * 4 * np.pi * np.cos(4 * np.pi * tau))
    np.testing.assert_allclose(d1, d1_exact, atol=1e-12)


def test_kinematics_and_tip_paths_as_arrays():
    flyer = kin.macroglossum_stellatarum()
    k = kin.FlappingKinematics(flyer, flyer.hover_stroke)
    t = np.linspace(0.0, 1.0 / flyer.frequency_hz, 50)
    a = k.angles(kin.WingSide.left, t)
    assert a["angles"].shape == (50, 3)
    np.testing.assert_allclose(a["angles"][0, 0], -0.5 * flyer.hover_stroke.stroke_amplitude, atol=1e-12)
    tip = k.tip_path_B(kin.WingSide.left, t, flyer.wing.planform.length)
    np.testing.assert_allclose(np.linalg.norm(tip, axis=1), flyer.wing.planform.length, rtol=1e-12)


def test_bad_arguments_raise_python_exceptions_with_the_cpp_message():
    with pytest.raises(flapfsi.DimensionError, match=r"outline must have shape \(N, 2\), got \(4, 3\)") as e:
        kin.WingPlanform.from_outline(np.zeros((4, 3)))
    assert isinstance(e.value, ValueError) and isinstance(e.value, flapfsi.Error)
    with pytest.raises(flapfsi.ConfigError, match="same length"):
        kin.FourierSeries(0.0, np.array([1.0, 2.0]), np.array([1.0]))
    with pytest.raises(TypeError):
        kin.FourierSeries(0.0, "not an array", np.array([1.0]))
    with pytest.raises(flapfsi.UnknownKeyError) as e:
        flapfsi.parse_case("[flyer]\nwing_mas_ratio = 0.1\n", "bad.toml")
    assert isinstance(e.value, KeyError) and "wing_mas_ratio" in str(e.value)
    with pytest.raises(flapfsi.CaseTypeError) as e:
        flapfsi.parse_case("", "x.toml", overrides={"flyer.frequency_hz": "fast"})
    assert isinstance(e.value, TypeError) and "expected a number, got a string" in str(e.value)
    with pytest.raises(flapfsi.ConfigError, match="must be > 0 kg"):
        flapfsi.parse_case("[flyer]\ntotal_mass_kg = -1\n", "x.toml")
    with pytest.raises(flapfsi.CaseFileError) as e:
        flapfsi.load_case("/nonexistent.toml")
    assert isinstance(e.value, OSError)
    with pytest.raises(flapfsi.CaseTypeError):
        flapfsi.parse_case("", "x.toml", overrides={"flyer.frequency_hz": [1, 2]})


def test_builder_is_the_cpp_builder():
    flyer = kin.macroglossum_stellatarum()
    sim = (flapfsi.sim.Simulation.builder().flyer(flyer).dofs(flapfsi.dynamics.DofMask.longitudinal())
           .aero(flapfsi.aero.QuasiSteadyModel(flyer)).trim_hover(True).duration_beats(2).record_every(10)
           .build())
    r = sim.run()
    assert r["summary"]["status"] == "completed"
    assert sim.steps_done == sim.total_steps == 400
    assert abs(r["summary"]["trim"]["residual_over_weight"]) < 1e-6
    assert len(r["history"]["t_s"]) == 41


def test_same_case_from_python_and_the_command_gives_identical_history(tmp_path, main_case, cli):
    overrides = {"dynamics.duration_beats": 3, "flyer.wing_mass_ratio": 0.0}
    res = flapfsi.run(main_case, overrides=overrides, output_dir=tmp_path / "py")
    subprocess.run([cli, "run", str(main_case), "--output", str(tmp_path / "cli"),
                    "--set", "dynamics.duration_beats=3", "--set", "flyer.wing_mass_ratio=0.0"],
                   check=True, capture_output=True)
    for f in ("history.csv", "wingtips.csv", "case.toml"):
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f
    # The arrays are the file's columns at full precision.
    csv = np.genfromtxt(tmp_path / "py" / "history.csv", delimiter=",", names=True)
    for name in ("t_s", "x_m", "pitch_deg", "Fz_N"):
        np.testing.assert_allclose(res.history[name], csv[name], rtol=1e-6, atol=1e-12)
    assert res.summary["status"] == "completed"


def test_progress_callback_sees_increasing_fractions(main_case):
    seen = []
    flapfsi.run(main_case, overrides={"dynamics.duration_beats": 2, "trim.enabled": False},
                progress=seen.append, progress_interval_steps=40)
    assert seen == sorted(seen) and seen[-1] == pytest.approx(1.0) and len(seen) >= 10


def test_keyboard_interrupt_leaves_consistent_resumable_state(tmp_path, main_case):
    case = flapfsi.load_case(main_case, {"dynamics.duration_beats": 3000})
    simulation = flapfsi.sim.Simulation.from_case(case)
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    t0 = time.time()
    with pytest.raises(KeyboardInterrupt, match="can be resumed"):
        simulation.run(output_dir=str(tmp_path / "int"), case=case, progress_interval_steps=20)
    timer.cancel()
    assert time.time() - t0 < 30
    summary = (tmp_path / "int" / "summary.json").read_text()
    assert '"status": "interrupted"' in summary
    rows = (tmp_path / "int" / "history.csv").read_text().splitlines()
    assert len(rows) > 2 and all(len(r.split(",")) == 14 for r in rows)
    assert not (tmp_path / "int.partial").exists()
    done = simulation.steps_done
    assert 0 < done < simulation.total_steps
    simulation.step()
    assert simulation.steps_done == done + 1


def test_flow_case_from_python_writes_what_the_command_writes(tmp_path, cli):
    case = SOURCE_DIR / "examples" / "validation" / "cavity2d_re100.toml"
    overrides = {"flow.cells": 8, "flow.t_end": 0.5}
    res = flapfsi.run(case, overrides=overrides, output_dir=tmp_path / "py")
    subprocess.run([cli, "run", str(case), "--output", str(tmp_path / "cli"),
                    "--set", "flow.cells=8", "--set", "flow.t_end=0.5"], check=True, capture_output=True)
    for f in ("centreline_u.csv", "centreline_v.csv", "case.toml"):
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f
    assert res.summary["status"] == "completed"
    assert res.summary["nodes"] == 81
    assert res.history["t"][-1] == pytest.approx(res.summary["t_end"])
    with pytest.raises(flapfsi.ConfigError, match="pass output_dir"):
        flapfsi.run(case, overrides=overrides)
