"""Simulations in other processes: a Pool runs two scenarios as a serial loop does."""

import multiprocessing

import pytest

import skyprune
from conftest import scenario_file, without_wall_clock

RUNS = [("paper_step.yaml", {"duration_s": 2.0}), ("paper_disturbance.yaml", {"duration_s": 2.0, "seed": 3})]


def run_file(job):
    name, overrides = job
    return without_wall_clock(skyprune.Simulation(skyprune.load_scenario(scenario_file(name), overrides)).run())


def run_scenario(scenario):
    return without_wall_clock(skyprune.Simulation(scenario).run())


@pytest.mark.parametrize("method", ["fork", "spawn"])
def test_a_pool_runs_what_a_loop_runs(method):
    serial = [run_file(job) for job in RUNS]
    with multiprocessing.get_context(method).Pool(2) as pool:
        parallel = pool.map(run_file, RUNS)
        # A Scenario travels to the worker too (pickled as its expanded YAML).
        scenarios = [skyprune.load_scenario(scenario_file(name), overrides) for name, overrides in RUNS]
        handed = pool.map(run_scenario, scenarios)
    assert parallel == serial
    assert handed == serial
    assert serial[0]["scenario"] == "paper_step" and serial[1]["seed"] == 3
