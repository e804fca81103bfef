"""skyprune.Simulation: stepping and state, determinism, run() against the command line, telemetry."""

import csv
import json
import os
import signal
import subprocess
import sys
import threading
import time
import types

import numpy as np
import pytest

import skyprune
from conftest import scenario_file, without_wall_clock


def load(name, **overrides):
    return skyprune.load_scenario(scenario_file(name), overrides=overrides)


def test_stepping_and_the_state():
    sim = skyprune.Simulation(load("paper_step.yaml", duration_s=1.0))
    assert (sim.tick, sim.t_s, sim.done, sim.exit_status) == (0, 0.0, False, "running")
    assert sim.dt_s == 0.001 and sim.control_dt_s == 0.002 and sim.total_ticks == 1000
    sim.step()
    assert sim.tick == 1
    sim.step(9)
    assert sim.tick == 10
    sim.advance_to(0.5)
    assert sim.tick == 500 and sim.t_s == 0.5
    sim.advance_to(0.25)  # already past: nothing happens
    assert sim.tick == 500

    st = sim.state
    assert st["tick"] == 500 and st["t_s"] == 0.5 and st["control_tick"] == 250
    assert st["phase"] == "tracking" and st["phase_index"] is None and st["cut"] is None
    assert st["exit_status"] == "running" and st["exit_reason"] is None and not st["done"]
    for group, key, shape in [("truth", "position_m", (3,)), ("truth", "quaternion_wxyz", (4,)),
                              ("truth", "attitude_rad", (3,)), ("truth", "rate_radps", (3,)),
                              ("readings", "gyro_radps", (3,)), ("reference", "attitude_rad", (3,))]:
        assert st[group][key].shape == shape and st[group][key].dtype == np.float64, (group, key)
    assert st["torque_cmd_Nm"].shape == (3,) and st["rotor_speeds_radps"].shape == (4,)
    assert st["allocation_mode"] == "free"
    # Level hover at 20 m until the references step at 0.5 s.
    assert abs(st["truth"]["position_m"][2] - 20.0) < 0.05
    assert np.allclose(st["truth"]["attitude_rad"][:2], 0.0, atol=0.01)
    assert np.linalg.norm(st["truth"]["quaternion_wxyz"]) == pytest.approx(1.0)
    sim.advance_to(1.0)
    st = sim.state
    assert sim.done and st["exit_status"] == "completed" and sim.tick == 1000
    assert st["reference"]["attitude_rad"][0] == pytest.approx(0.2)
    sim.step()  # nothing once done
    assert sim.tick == 1000
    with pytest.raises(ValueError):
        sim.step(-1)


def test_the_state_of_a_cut():
    sim = skyprune.Simulation(load("paper_cut_45mm.yaml"))
    sim.advance_to(0.5)
    st = sim.state
    assert st["phase"] == "settle" and st["phase_index"] == 0
    cut = st["cut"]
    assert cut["contact"] is False and cut["depth_m"] == 0.0 and cut["failure"] is None and cut["separation"] is None
    assert cut["saw_state"] == "off" and cut["no_load_speed_radps"] > 500.0
    sim.advance_to(12.0)
    cut = sim.state["cut"]
    assert cut["separation"] in ("cut_through", "snapped") and cut["first_contact_s"] < cut["separation_s"]


def test_the_state_of_a_twin_blade_cut_has_each_blade():
    sim = skyprune.Simulation(load("paper_cut_45mm_twin_blade.yaml"))
    sim.advance_to(4.0)  # mid-cut
    cut = sim.state["cut"]
    assert len(cut["blades"]) == 2
    for blade in cut["blades"]:
        assert blade["depth_m"] > 0.0 and blade["blade_speed_radps"] > 500.0 and blade["saw_state"] == "cutting"
    # The combined cut: blade 0's depth, the blades' forces summed.
    assert cut["depth_m"] == cut["blades"][0]["depth_m"]
    assert cut["cutting_force_N"] == pytest.approx(sum(b["cutting_force_N"] for b in cut["blades"]), rel=1e-12)
    summary = sim.run()
    assert summary["cut"]["success"] and [b["spin"] for b in summary["cut"]["blades"]] == ["ccw", "cw"]
    # One blade: no per-blade entries.
    one = skyprune.Simulation(load("paper_cut_45mm.yaml", duration_s=1.0))
    one.step()
    assert "blades" not in one.state["cut"]


def test_same_scenario_same_run_and_reset_repeats_it():
    sc = load("paper_disturbance.yaml", duration_s=1.0)
    a, b = skyprune.Simulation(sc), skyprune.Simulation(sc)
    a.run()
    b.advance_to(0.3)
    b.advance_to(1.0)
    for name, column in a.telemetry.items():
        assert np.array_equal(column, b.telemetry[name]), name
    first = a.telemetry
    a.reset()
    assert a.tick == 0 and len(a.telemetry["t_s"]) == 0 and not a.done
    a.run()
    assert np.array_equal(a.telemetry["roll_rad"], first["roll_rad"])
    a.reset(seed=2)  # other sensor noise: another trajectory
    assert a.scenario.seed == 2
    a.run()
    assert not np.array_equal(a.telemetry["roll_rad"], first["roll_rad"])


@pytest.mark.parametrize("name", ["paper_step.yaml", "paper_cut_45mm.yaml"])
def test_run_writes_what_the_command_line_writes(name, skyprune_binary, tmp_path):
    path = scenario_file(name)
    subprocess.run([skyprune_binary, "run", path, "--out", str(tmp_path / "cli"), "--no-progress"], check=True)
    sim = skyprune.Simulation(skyprune.load_scenario(path))
    summary = sim.run(out_dir=tmp_path / "py")
    cli_summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert without_wall_clock(summary) == without_wall_clock(cli_summary)
    assert without_wall_clock(json.loads((tmp_path / "py" / "summary.json").read_text())) == without_wall_clock(cli_summary)
    for f in ("telemetry.csv", "scenario.yaml", "poses.bin"):
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f
    cli_meshes = sorted(p.name for p in (tmp_path / "cli").glob("meshes/*"))
    assert sorted(p.name for p in (tmp_path / "py").glob("meshes/*")) == cli_meshes
    assert not list((tmp_path / "py").glob("*.tmp"))
    with pytest.raises(RuntimeError, match="already ended"):
        sim.run()


def test_a_hexacopter_has_six_rotor_columns_and_speeds(tmp_path):
    sim = skyprune.Simulation(load("paper_step_hex.yaml", duration_s=0.5))
    assert len(sim.state["rotor_speeds_radps"]) == 6
    sim.run(out_dir=tmp_path)
    with open(tmp_path / "telemetry.csv", newline="") as f:
        header = next(csv.reader(f))
    assert list(sim.telemetry) == header == skyprune.telemetry_columns(6)
    assert header[17:23] == [f"rotor{i}_radps" for i in range(1, 7)]
    # Hovering at 9 kg on six rotors of k_f 5.53e-5: each near sqrt(m g / 6 k_f) = 516 rad/s.
    assert abs(sim.telemetry["rotor1_radps"][0] - (9.0 * 9.81 / (6 * 5.53e-5)) ** 0.5) < 5.0


def read_telemetry_csv(folder):
    """A run folder's telemetry.csv as (header, rows of strings)."""
    with open(folder / "telemetry.csv", newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def assert_column_is_the_csv(column, text, name, rtol, atol):
    """A telemetry array against the file's printed column: strings and integers exactly, reals to
    the printed precision (rtol, atol)."""
    if column.dtype.kind == "U":
        assert list(column) == text, name
    elif column.dtype.kind == "i":
        assert np.array_equal(column, np.array(text, dtype=float).astype(np.int64)), name
    else:
        np.testing.assert_allclose(column, np.array(text, dtype=float), rtol=rtol, atol=atol, err_msg=name)


def test_the_telemetry_arrays_are_the_csv(tmp_path):
    sim = skyprune.Simulation(load("paper_disturbance.yaml", duration_s=2.0))
    sim.run(out_dir=tmp_path)
    header, rows = read_telemetry_csv(tmp_path)
    tel = sim.telemetry
    assert list(tel) == header == skyprune.telemetry_columns()
    assert len(rows) == len(tel["t_s"]) == 200  # 100 Hz over 2 s
    for i, name in enumerate(header):
        # The CSV prints 6 or 7 significant digits (t_s: 4 decimals): half a unit of the last.
        assert_column_is_the_csv(tel[name], [r[i] for r in rows], name, rtol=5.01e-6,
                                 atol=5.01e-5 if name == "t_s" else 1e-300)


def test_telemetry_frame_needs_pandas(monkeypatch):
    sim = skyprune.Simulation(load("paper_step.yaml", duration_s=0.2))
    sim.run()
    monkeypatch.setitem(sys.modules, "pandas", None)  # as if it were not installed
    with pytest.raises(ImportError, match="pandas"):
        sim.telemetry_frame()
    fake = types.ModuleType("pandas")
    fake.DataFrame = lambda columns: ("frame", columns)
    monkeypatch.setitem(sys.modules, "pandas", fake)
    kind, columns = sim.telemetry_frame()
    assert kind == "frame" and list(columns) == skyprune.telemetry_columns() and len(columns["t_s"]) == 20


def test_the_gil_is_released_while_cpp_steps():
    sim = skyprune.Simulation(load("paper_step.yaml", duration_s=300.0))  # about half a second of C++
    worker = threading.Thread(target=sim.run)
    start = time.perf_counter()
    worker.start()
    stamps = []
    while worker.is_alive():
        stamps.append(time.perf_counter())
    run_s = time.perf_counter() - start
    assert sim.done and len(stamps) > 10
    # While the worker is inside C++, this thread keeps running: no gap as long as the run.
    assert np.max(np.diff(stamps)) < 0.5 * run_s, (np.max(np.diff(stamps)), run_s)


def test_one_caller_at_a_time():
    class SelfStepping:
        def __init__(self):
            self.sim = None

        def update(self, obs):
            self.sim.step()  # re-entering its own simulation
            return (0.0, 0.0, 0.0)

    law = SelfStepping()
    sim = skyprune.Simulation(load("paper_step.yaml", duration_s=0.1), controller=law)
    law.sim = sim
    sim.run()
    assert sim.exit_status == "controller_error"
    assert "already stepping" in sim.exit_reason


def test_ctrl_c_stops_a_long_run():
    sim = skyprune.Simulation(load("paper_step.yaml", duration_s=3000.0))
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    start = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        sim.run()
    timer.join()
    assert time.perf_counter() - start < 5.0  # not the 3000 s of the scenario (a minute or more)
    # The run's observers went with it: the simulation is back at its start, and runs again.
    assert sim.tick == 0 and not sim.done
    sim.advance_to(0.1)
    assert sim.tick == 100
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        sim.advance_to(3000.0)
    timer.join()
    assert 100 < sim.tick < sim.total_ticks


def test_a_residual_torque_adds_to_the_scenarios_law():
    sc = load("paper_step.yaml", duration_s=1.0)
    plain, residual = skyprune.Simulation(sc), skyprune.Simulation(sc, residual_torque=True)
    plain.run()
    residual.run()  # a zero residual is the law alone, tick for tick
    assert np.array_equal(plain.telemetry["torque_cmd_x_Nm"], residual.telemetry["torque_cmd_x_Nm"])
    residual.reset()
    assert np.array_equal(residual.residual_torque, [0.0, 0.0, 0.0]) and residual.law_observation is None
    residual.advance_to(0.2)
    before = residual.state["torque_cmd_Nm"]
    residual.set_residual_torque([2.0, 0.0, 0.0])
    residual.step(2)  # the next control tick
    assert residual.state["torque_cmd_Nm"][0] == pytest.approx(before[0] + 2.0, abs=0.5)
    assert residual.law_observation["t_s"] == pytest.approx(0.2)
    with pytest.raises(ValueError, match="non-finite"):
        residual.set_residual_torque([np.nan, 0.0, 0.0])
    with pytest.raises(RuntimeError, match="residual_torque=True"):
        plain.set_residual_torque([1.0, 0.0, 0.0])


def test_advance_to_far_past_the_end_runs_to_the_end():
    # t_s / dt beyond int64 (from ~9.2e15 s at 1 kHz) once overflowed and did nothing.
    sc = skyprune.load_scenario(scenario_file("paper_step.yaml"), overrides={"duration_s": 0.2})
    for t_s in [9e15, 1e16, 1e300]:
        sim = skyprune.Simulation(sc)
        sim.advance_to(t_s)
        assert sim.done and abs(sim.state["t_s"] - 0.2) < 1e-9


def test_a_missions_own_columns_are_in_the_telemetry_arrays(tmp_path):
    # The twin blade's cut: the feed loop's five columns, then each blade's four (docs/reference.md),
    # after the contract's, as telemetry.csv has them.
    sim = skyprune.Simulation(load("paper_cut_45mm_twin_blade.yaml", duration_s=4.0))
    sim.run(out_dir=tmp_path)
    header, rows = read_telemetry_csv(tmp_path)
    tel = sim.telemetry
    assert list(tel) == header
    own = header[len(skyprune.telemetry_columns()):]
    assert own[:5] == ["feed_v_ref_mps", "feed_v_est_mps", "feed_resistance_N", "feed_forward_N", "feed_duct_N"]
    assert own[5:] == [f"blade{i}_{c}" for i in (0, 1) for c in ("speed_radps", "cut_depth_m", "cutting_force_N", "contact")]
    for name in own:  # printed with 4 or 6 significant digits
        i = header.index(name)
        assert_column_is_the_csv(tel[name], [r[i] for r in rows], name, rtol=5.01e-4, atol=1e-12)
    assert tel["blade0_cut_depth_m"].max() > 0.01 and tel["blade1_cut_depth_m"].max() > 0.01  # both blades cut
