"""The experiment scripts' bookkeeping (``experiments/common.py``): where a result's command is
kept and how ``meta.json`` adds up over calls. No training, no compilation."""

import argparse
import functools
import importlib.metadata
import json
import math
import shlex
import shutil
import sys
from pathlib import Path

import jax
import numpy as np
import pytest

from pixels2legs.apps import sweep
from pixels2legs.learn import ars, options, progress

EXPERIMENTS = Path(__file__).resolve().parents[1] / "experiments"
sys.path[:0] = [str(EXPERIMENTS), str(EXPERIMENTS / "gpu")]
import ars_signal  # noqa: E402
import best_member  # noqa: E402
import big_cnn  # noqa: E402
import climb  # noqa: E402
import common  # noqa: E402
import goal_bearing  # noqa: E402
import goal_bound  # noqa: E402
import goal_paths  # noqa: E402
import hl_period  # noqa: E402
import keep_run  # noqa: E402
import latent_space  # noqa: E402
import ll_turns  # noqa: E402
import ll_under_rule  # noqa: E402
import map_oracle  # noqa: E402
import memory_ablation  # noqa: E402
import normalizer_drift  # noqa: E402
import oracle_hl  # noqa: E402
import solve_curve  # noqa: E402
import switch_error  # noqa: E402
import tg_speed  # noqa: E402
import trajectories  # noqa: E402


@pytest.fixture
def make_experiment(tmp_path, monkeypatch):
    """Experiments (``cpu``: of the CPU study, else capped GPU runs) living under ``tmp_path``."""
    monkeypatch.setattr(common, "ROOT", tmp_path / "experiments")
    monkeypatch.setattr(common, "REPO", tmp_path)

    def make(cpu: bool) -> common.Experiment:
        args = argparse.Namespace(small=False, cpu=cpu, minutes=10.0, stop_after=None,
                                  iterations=5)
        return common.Experiment("study", args)
    return make


@pytest.fixture
def experiment(make_experiment):
    """An Experiment of the CPU study whose work and results live under ``tmp_path``."""
    return make_experiment(cpu=True)


def test_labels_become_directory_names():
    assert common.slug(common.HIERARCHICAL) == "hierarchical-hrl"
    assert common.slug("cliff LL, fine-tuned") == "cliff-LL-fine-tuned"


def test_a_subset_of_hl_periods_gets_its_own_figure():
    assert hl_period.chosen(None, "") == (list(hl_period.PERIODS), "goal")
    assert hl_period.chosen(None, "cpu") == (["50", "150", "300", "variable"], "goal")
    assert hl_period.chosen(["variable", "50", "150", "300"], "cpu")[1] == "goal"
    assert hl_period.chosen(["variable", "1"], "cpu") == (["1", "variable"], "goal-1-variable")
    assert hl_period.chosen(["50", "150", "300", "variable"], "")[1] == "goal-50-150-300-variable"
    assert hl_period.chosen(None, "", "cliff") == (list(hl_period.PERIODS), "cliff")
    assert hl_period.chosen(["1", "variable"], "", "cliff")[1] == "cliff-1-variable"


def test_the_big_hls_parameters_are_counted_on_each_task_it_trains():
    counts = big_cnn.parameter_counts(["cliff", "maze"])
    assert set(counts) == {"cliff", "maze"} and set(counts["cliff"]) == set(big_cnn.KINDS)
    assert counts["cliff"]["hrl-big"]["total"] > 1e5 > counts["cliff"]["hrl"]["total"]
    for kind in big_cnn.KINDS:  # the maze's 4 task numbers feed the HL's first layer
        assert counts["maze"][kind]["high"] > counts["cliff"][kind]["high"]
        assert counts["maze"][kind]["low"] == counts["cliff"][kind]["low"]


def test_commands_are_named_from_the_repo_root(experiment, tmp_path):
    line = common.command_line("sweep", ["--out", str(tmp_path / "experiments" / "work" / "x")])
    assert line == "python -m pixels2legs.sweep --out experiments/work/x"


def test_a_policy_is_named_from_the_repo_root_or_as_it_is_outside_the_repo(tmp_path):
    assert common.from_repo(common.REPO / "experiments" / "x") == "experiments/x"
    assert common.from_repo(tmp_path / "run") == str(tmp_path.resolve() / "run")


def test_a_sweep_of_an_earlier_call_keeps_its_command(experiment):
    sweep_dir = experiment.work / "maze-from-scratch"
    sweep_dir.mkdir(parents=True)
    assert "begun in an earlier call" in common.earlier_command(sweep_dir)
    (sweep_dir / common.COMMAND_FILE).write_text("python -m pixels2legs.sweep --task maze\n")
    assert common.earlier_command(sweep_dir) == "python -m pixels2legs.sweep --task maze"


def test_entries_of_earlier_calls_stay_in_meta(experiment):
    experiment.commands = ["first"]
    experiment.finish_entries({"cliff": {"eval_return": 1.6}})
    experiment.commands = ["second"]
    experiment.finish_entries({"maze": {"eval_return": 1.4}}, parameters={"hrl": 3275})
    meta = json.loads((experiment.results / "meta.json").read_text())
    assert set(meta["results"]) == {"cliff", "maze", "parameters"}
    assert meta["results"]["parameters"] == {"hrl": 3275}  # shared: no card or commands added
    assert meta["results"]["cliff"]["commands"] == ["first"]
    assert meta["results"]["maze"]["commands"] == ["second"]
    assert meta["results"]["maze"]["card"] == meta["card"]
    assert meta["versions"]["mujoco"] == importlib.metadata.version("mujoco")
    assert experiment.results == experiment.work.parents[2] / "results" / "study" / "cpu-1000"


def test_each_entry_keeps_its_own_commands(experiment):
    experiment.record("sweep", ["--task", "goal"])
    for task in ("cliff", "maze"):
        with experiment.entry(task):
            experiment.record("sweep", ["--task", task])
    experiment.finish_entries({"cliff": {}, "maze": {}, "goal": {}})
    results = json.loads((experiment.results / "meta.json").read_text())["results"]
    assert results["cliff"]["commands"] == ["python -m pixels2legs.sweep --task cliff"]
    assert results["maze"]["commands"] == ["python -m pixels2legs.sweep --task maze"]
    assert len(results["goal"]["commands"]) == 3  # ran outside any entry: the whole call's


def test_a_capped_sweeps_command_file_holds_the_whole_cap(make_experiment, monkeypatch):
    experiment = make_experiment(cpu=False)

    def finished_sweep(argv):  # what a sweep leaves behind, without training one
        out = Path(argv[argv.index("--out") + 1])
        (out / common.members.MEMBERS_DIR / "seed-0").mkdir(parents=True)
        (out / common.members.RESULTS_FILE).write_text("member,iterations\nseed-0,5\n")
        experiment.record("sweep", argv)

    monkeypatch.setattr(experiment, "run_sweep", finished_sweep)
    experiment.seeds("maze-hrl", ["--task", "maze"])
    kept = (experiment.work / "maze-hrl" / common.COMMAND_FILE).read_text()
    assert kept.rstrip().endswith("--quiet --minutes 10")
    assert experiment.commands[-1].endswith("--quiet --minutes 10.00")  # this call's share


def test_a_calls_sweep_leaves_its_start_out_of_the_calls_minutes(make_experiment, monkeypatch):
    experiment = make_experiment(cpu=False)
    experiment.args.stop_after = 5.0  # the call's wall clock; the sweep compiles first
    ran = []
    monkeypatch.setattr(experiment, "run_sweep", ran.append)
    with pytest.raises(SystemExit):  # the fake sweep trains nothing: the call ends
        experiment.seeds("maze-hrl", ["--task", "maze"])
    assert ran[0][-2:] == ["--minutes", "4.00"]


def test_a_sweep_scored_at_a_lower_cap_trains_on_to_this_calls(make_experiment, monkeypatch):
    experiment = make_experiment(cpu=False)  # a cap of 10 minutes or 5 iterations
    sweep_dir = experiment.work / "cliff"
    (sweep_dir / common.members.MEMBERS_DIR / "seed-0").mkdir(parents=True)
    (sweep_dir / common.sweep.SWEEP_FILE).write_text("{}")

    def trained(iterations: int, seconds: float, scored: int | None = None) -> None:
        common.progress.write_rows(
            sweep_dir / common.members.MEMBERS_DIR / "seed-0" / common.progress.CSV_FILE,
            [{"iteration": i + 1, "seconds": seconds} for i in range(iterations)],
            ["iteration", "seconds"])
        (sweep_dir / common.members.RESULTS_FILE).write_text(
            f"member,iterations\nseed-0,{scored or iterations}\n")

    trained(3, 60.0)  # scored by hand after 3 minutes
    assert not experiment.finished(sweep_dir)
    resumed = []
    monkeypatch.setattr(experiment, "run_sweep", resumed.append)
    with pytest.raises(SystemExit):  # trained nothing here: the call ends, its old results
        experiment.seeds("cliff", ["--task", "cliff"])  # not drawn as the cap's
    assert resumed[0][:4] == ["--resume", str(sweep_dir), "--quiet", "--iterations"]
    assert resumed[0][4] == "5"
    trained(5, 60.0, scored=3)  # trained on to the cap, killed before it was scored again
    assert not experiment.finished(sweep_dir)
    trained(5, 60.0)  # the iteration cap reached
    assert experiment.finished(sweep_dir)
    trained(2, 330.0)  # the minutes' cap reached
    assert experiment.finished(sweep_dir)
    trained(4, 148.0)  # 9.9 minutes: stopped by the cap, whose clock also ran while it logged
    assert experiment.finished(sweep_dir)
    trained(4, 100.0)  # 6.7 minutes: more than an iteration short
    assert not experiment.finished(sweep_dir)
    experiment.args.iterations = 50  # so that only the minutes' cap ends it
    trained(40, 14.4)  # 9.6 minutes: over an iteration short, but within the time between
    assert experiment.finished(sweep_dir)
    trained(40, 13.5)  # 9.0 minutes
    assert not experiment.finished(sweep_dir)


def begun_sweep(experiment, monkeypatch, logged: int, kept: int) -> tuple[Path, list]:
    """A sweep begun in an earlier call: ``logged`` iterations of 148 s in its log, checkpoints
    through ``kept``; and the list that collects what ``run_sweep`` is asked to run."""
    sweep_dir = experiment.work / "cliff"
    member = sweep_dir / common.members.MEMBERS_DIR / "seed-0"
    member.mkdir(parents=True)
    (sweep_dir / common.sweep.SWEEP_FILE).write_text("{}")
    common.progress.write_rows(member / common.progress.CSV_FILE,
                               [{"iteration": i + 1, "seconds": 148.0} for i in range(logged)],
                               ["iteration", "seconds"])
    monkeypatch.setattr(common.checkpoints, "manager",
                        lambda d: argparse.Namespace(latest_step=lambda: kept))
    ran = []
    monkeypatch.setattr(experiment, "run_sweep", ran.append)
    return sweep_dir, ran


def test_a_sweep_trained_to_its_cap_but_not_scored_is_scored_without_training(
        make_experiment, monkeypatch):
    experiment = make_experiment(cpu=False)  # a cap of 10 minutes or 5 iterations
    sweep_dir, ran = begun_sweep(experiment, monkeypatch, logged=4, kept=4)  # 9.9 minutes
    experiment.seeds("cliff", ["--task", "cliff"])
    assert ran == [["--resume", str(sweep_dir), "--iterations", "4", "--quiet"]]


def test_a_sweep_killed_past_its_last_checkpoint_trains_the_minutes_it_lost(
        make_experiment, monkeypatch):
    experiment = make_experiment(cpu=False)
    _, ran = begun_sweep(experiment, monkeypatch, logged=5, kept=2)  # 12.3 minutes, 4.9 kept
    with pytest.raises(SystemExit):  # the fake sweep trains nothing: the call ends
        experiment.seeds("cliff", ["--task", "cliff"])
    assert ran[0][-2:] == ["--minutes", "5.07"]  # 10 minutes less those of iterations 1, 2


def test_a_cpu_studys_sweep_trains_to_its_iterations_whatever_its_minutes(
        make_experiment, monkeypatch):
    experiment = make_experiment(cpu=True)  # its sweeps have no minutes' cap
    sweep_dir, ran = begun_sweep(experiment, monkeypatch, logged=5, kept=5)  # past 10 minutes
    with pytest.raises(SystemExit):  # the fake sweep trains nothing: the call ends
        experiment.seeds("cliff", ["--task", "cliff"])
    assert ran == [["--resume", str(sweep_dir), "--quiet"]]


def test_figures_that_name_one_sweeps_prefix_share_its_sweeps(experiment, monkeypatch):
    trained = []

    def finished_seeds(label, options):  # a finished sweep of one seed, without training it
        trained.append(label)
        sweep_dir = experiment.work / label
        member = sweep_dir / common.members.MEMBERS_DIR / "seed-0"
        member.mkdir(parents=True, exist_ok=True)
        for table in (common.members.RESULTS_FILE, common.members.UNTRAINED_FILE):
            (sweep_dir / table).write_text(
                f"member,mean_return,success_rate,iterations\nseed-0,{len(label)},0,5\n")
        return [member]

    monkeypatch.setattr(experiment, "seeds", finished_seeds)
    monkeypatch.setattr(experiment, "curves", lambda *args: None)
    experiment.compare("goal", {"variable": []}, "all periods")
    subset = experiment.compare("goal-1-variable", {"1": [], "variable": []}, "two",
                                sweeps="goal")
    assert trained == ["goal-variable", "goal-1", "goal-variable"]
    assert subset["variable"]["eval_return"] == len("goal-variable")
    assert (experiment.results / "goal-1-variable-variable-results.csv").exists()


def test_settings_trained_as_variants_of_one_sweep_are_grouped_by_their_label(experiment,
                                                                              monkeypatch):
    sweep_dir = experiment.work / "cliff"
    names = {f"seed{s}-{slug}": label for label, slug in (("1-D", "1-D"), ("8 D", "8-D"))
             for s in (0, 1)}

    def finished_seeds(label, options):  # a finished sweep of 2 variants x 2 seeds, untrained
        assert label == "cliff" and options == [
            "--task", "cliff", "--variant=1-D=--latent-active 1",
            "--variant=8 D=--latent-active 8"]
        rows = "".join(f"{n},{v},{10 * int(v[0]) + int(n[4])},0,5\n" for n, v in names.items())
        for table in (common.members.RESULTS_FILE, common.members.UNTRAINED_FILE):
            (sweep_dir / table).parent.mkdir(parents=True, exist_ok=True)
            (sweep_dir / table).write_text(
                f"member,variant,mean_return,success_rate,iterations\n{rows}")
        return [sweep_dir / common.members.MEMBERS_DIR / n for n in sorted(names)]

    drawn = {}
    monkeypatch.setattr(experiment, "seeds", finished_seeds)
    monkeypatch.setattr(experiment, "curves", lambda file, groups, title: drawn.update(groups))
    results = experiment.compare_members(
        "cliff", ["--task", "cliff"], {"1-D": ["--latent-active", "1"],
                                       "8 D": ["--latent-active", "8"]}, "t")
    assert {label: [d.name for d in dirs] for label, dirs in drawn.items()} == {
        "1-D": ["seed0-1-D", "seed1-1-D"], "8 D": ["seed0-8-D", "seed1-8-D"]}
    assert results["1-D"]["eval_return_per_seed"] == [10.0, 11.0]
    assert results["8 D"]["eval_return"] == 80.5
    assert (experiment.results / "cliff-results.csv").exists()


def test_the_drift_between_two_normalizers_is_the_mean_shift_in_stds_and_the_std_ratio():
    loaded = ars.Normalizer(mean=np.array([0.0, 1.0]), std=np.array([2.0, 1.0]))
    drifted = ars.Normalizer(mean=np.array([1.0, 1.0]), std=np.array([1.0, 1.5]))
    assert normalizer_drift.shift(drifted, loaded) == {
        "largest_mean_shift": 0.5, "least_std_ratio": 0.5, "largest_std_ratio": 1.5}
    assert normalizer_drift.shift(loaded, loaded)["largest_mean_shift"] == 0.0


def test_best_member_ranks_a_sweeps_members_by_their_last_training_returns(tmp_path):
    for name, returns in {"low": [5.0, 1.0], "high": [0.0, 2.0], "empty": []}.items():
        run_dir = tmp_path / "members" / name
        run_dir.mkdir(parents=True)
        if returns:
            progress.write_rows(run_dir / progress.CSV_FILE,
                                [{"iteration": i + 1, "mean_return": r}
                                 for i, r in enumerate(returns)], ["iteration", "mean_return"])
    ranked = best_member.members(tmp_path)
    assert [(member.name, iteration) for _, member, iteration in ranked] == [
        ("low", "2"), ("high", "2")]
    assert ranked[0][0] == pytest.approx(3.0)


def test_climb_fits_the_goal_share_and_return_per_training_minute(tmp_path):
    lines = ["iteration,seconds,mean_return,goal"]
    lines += [f"{i},30,{1 + 0.05 * i},{0.40 + 0.005 * i}" for i in range(1, 9)]
    (tmp_path / "progress.csv").write_text("\n".join(lines) + "\n")
    c = climb.climb(str(tmp_path))
    assert c["iterations"] == 8 and c["minutes"] == pytest.approx(4.0)
    assert c["goal_points_per_minute"] == pytest.approx((1.0, 0.0), abs=1e-9)
    assert c["return_per_minute"] == pytest.approx((0.1, 0.0), abs=1e-9)
    assert c["goal_points_per_iteration"] == pytest.approx((0.5, 0.0), abs=1e-9)
    assert climb.climb(str(tmp_path), first=4)["iterations"] == 4
    later = climb.climb(str(tmp_path), skip=2)
    assert later["iterations"] == 6 and later["minutes"] == pytest.approx(3.0)
    assert later["goal_points_per_minute"] == pytest.approx((1.0, 0.0), abs=1e-9)
    middle = climb.climb(str(tmp_path), first=3, skip=2)  # iterations 3 to 5
    assert middle["iterations"] == 3 and middle["minutes"] == pytest.approx(1.5)
    with pytest.raises(ValueError, match="--skip 8 leaves none"):
        climb.climb(str(tmp_path), skip=8)
    assert math.isnan(climb.slope(np.arange(2.0), np.arange(2.0))[0])


def test_solve_curve_places_each_evaluation_at_its_training_minutes(tmp_path):
    rows = [{"iteration": i, "seconds": 30.0, "mean_return": 0.5 * i, "env_steps": 10 * i}
            for i in (1, 2, 3, 4)]
    progress.write_rows(tmp_path / progress.CSV_FILE, rows, list(rows[0]))
    (tmp_path / "config.json").write_text(json.dumps({"task": "cliff"}))
    shipped = {"iteration": 4, "record": {"evaluation": {"mean_return": 8.5, "episodes": 256}}}
    (tmp_path / "cliff.json").write_text(json.dumps(shipped))
    assert solve_curve.minutes_by_iteration(tmp_path) == {0: 0.0, 1: 0.5, 2: 1.0, 3: 1.5, 4: 2.0}
    assert solve_curve.evaluation_point(tmp_path / "cliff.json", "mean_return") == (4, 8.5, 256)
    assert solve_curve.seed_prefix(tmp_path / "cliff.json") == ""
    (tmp_path / "member.json").write_text(json.dumps({"iteration": 2, "seed": 1.0}))
    assert solve_curve.seed_prefix(tmp_path / "member.json") == "seed 1: "
    assert solve_curve.run_name(tmp_path / "gpu-goal-paper-132" / "run") == "gpu-goal-paper-132"
    assert solve_curve.run_name(tmp_path / "goal-paper-132") == "goal-paper-132"
    solve_curve.main([str(tmp_path), str(tmp_path / "cliff.json"), "--out",
                      str(tmp_path / "curve.png"), "--also", str(tmp_path)])
    assert (tmp_path / "curve.png").stat().st_size > 0


def test_solve_curve_pools_one_checkpoints_evaluations_on_several_sets_of_worlds(tmp_path):
    def evaluation(name, iteration, success, episodes=256, **more):
        data = {"iteration": iteration, "success_rate": success, "episodes": episodes, **more}
        (tmp_path / name).write_text(json.dumps(data))
        return tmp_path / name
    paths = [evaluation("a.json", 9, 0.6), evaluation("b.json", 9, 0.5, 128, world_seed=1),
             evaluation("c.json", 4, 0.4), evaluation("m.json", 9, 0.1, seed=2.0)]
    points = {(p["prefix"], p["iteration"]): p
              for p in solve_curve.pooled_points(paths, "success_rate")}
    assert set(points) == {("", 9), ("", 4), ("seed 2: ", 9)}  # a sweep member stays apart
    nine = points[("", 9)]
    assert nine["value"] == pytest.approx((0.6 * 256 + 0.5 * 128) / 384)  # over all episodes
    assert (nine["low"], nine["high"], nine["episodes"]) == (0.5, 0.6, 384)
    assert solve_curve.point_label(nine) == "0.57 of 384 (0.50 to 0.60) (iteration 9)"
    assert solve_curve.point_label(points[("", 4)]) == "0.40 (iteration 4)"


def test_solve_curve_chain_puts_each_stage_after_the_one_it_began_from(tmp_path, monkeypatch):
    def stage(name, iterations, init_from=None, scored=()):
        rows = [{"iteration": i, "seconds": 60.0, "mean_return": 3.0, "goal": 0.01 * i}
                for i in range(1, iterations + 1)]
        (tmp_path / name).mkdir()
        progress.write_rows(tmp_path / name / progress.CSV_FILE, rows, list(rows[0]))
        (tmp_path / name / "config.json").write_text(
            json.dumps({"task": "goal", "init_from": init_from}))
        for i in scored:
            (tmp_path / name / f"evaluation-{i}.json").write_text(
                json.dumps({"iteration": i, "success_rate": 0.5, "episodes": 256}))
        return tmp_path / name
    first = stage("first", 6, scored=(3, 6))  # the second begins at its iteration 4: 6 unused
    second = stage("second", 2, init_from=str(first / "checkpoints" / "4"), scored=(2,))
    assert solve_curve.chain_stages(second) == [(first, 4), (second, 2)]
    stars = []
    monkeypatch.setattr(solve_curve.plt.Axes, "errorbar",
                        lambda axis, x, y, *a, **k: stars.append((x, y)))
    solve_curve.main([str(second), "--chain", "--out", str(tmp_path / "chain.png")])
    assert stars == [(3.0, 0.5), (6.0, 0.5)]  # minutes: 3 in the first, 4 + 2 in the second
    assert (tmp_path / "chain.png").stat().st_size > 0
    stage("lost", 1, init_from=str(first))
    with pytest.raises(SystemExit, match="without an iteration"):
        solve_curve.chain_stages(tmp_path / "lost")


def test_solve_curve_draws_goal_finding_as_the_share_of_episodes_at_the_goal(tmp_path,
                                                                             monkeypatch):
    rows = [{"iteration": i, "seconds": 60.0, "mean_return": 3.0, "goal": 0.1 * i}
            for i in (1, 2)]
    progress.write_rows(tmp_path / progress.CSV_FILE, rows, list(rows[0]))
    (tmp_path / "config.json").write_text(json.dumps({"task": "goal"}))
    drawn = []
    monkeypatch.setattr(solve_curve.plt.Axes, "plot",
                        lambda axis, x, y, *a, **k: drawn.append(list(np.ravel(y))))
    solve_curve.main([str(tmp_path), "--out", str(tmp_path / "curve.png")])
    assert drawn[0] == pytest.approx([0.1, 0.2])  # the goal column, not the return


def test_the_oracle_reads_the_goals_bearing_from_either_frames_task_input():
    import jax.numpy as jnp
    # robot at (1, 0) facing +x, target at the origin: behind it; facing +y: to its left
    assert float(oracle_hl.bearing_sin(jnp.array([1.0, 0.0, 1.0, 0.0]))) == pytest.approx(0.0)
    assert float(oracle_hl.bearing_sin(jnp.array([1.0, 0.0, 0.0, 1.0]))) == pytest.approx(1.0)
    robot_frame = jnp.array([0.0, 2.0, 0.0, 1.0])  # the goal 2 m to the left
    assert float(oracle_hl.bearing_sin(robot_frame, "robot")) == pytest.approx(1.0)


def test_the_gap_rule_keeps_the_bearing_when_free_and_steers_past_a_pillar_ahead():
    import jax.numpy as jnp
    from pixels2legs.envs import camera
    config = camera.CameraConfig()
    open_floor = jnp.ones((16, 16))
    assert float(oracle_hl.gap_heading(open_floor, 0.3, config, 1.5, 0.4, 8, 0.29)) == (
        pytest.approx(0.3, abs=0.05))
    pillar = open_floor.at[:8, 6:10].set(1.0 / config.max_range)  # 1 m ahead, in the middle
    heading = float(oracle_hl.gap_heading(pillar, 0.0, config, 1.5, 0.4, 8, 0.29))
    assert 0.2 < abs(heading) < 1.0  # past the pillar's edge, not straight on, not turned back
    ahead, left, seen = oracle_hl.seen_points(pillar, config, 8, 0.29)
    assert bool(seen[7]) and not bool(seen[0])
    assert float(ahead[7]) == pytest.approx(1.29) and float(left[7]) > 0 > float(left[8])


def test_the_gap_rule_on_the_map_sees_a_pillar_behind_the_camera_and_the_walls():
    import math
    import jax.numpy as jnp
    pillar_behind = jnp.array([[-1.0, 0.0]])  # the trunk at the origin faces +x
    ahead, left, seen = oracle_hl.map_points(jnp.zeros(2), 0.0, pillar_behind, 0.2, 6.5)
    assert bool(jnp.all(seen))
    assert float(jnp.min(jnp.hypot(ahead + 1.0, left))) == pytest.approx(0.2)  # its near side
    assert float(jnp.max(ahead)) == pytest.approx(6.5)  # the wall ahead
    back = oracle_hl.free_heading(ahead, left, seen, math.pi, 1.5, 0.4)
    assert 0.3 < abs(float(back)) < math.pi - 0.3  # not through the pillar behind
    turned = oracle_hl.map_points(jnp.array([0.0, 1.0]), math.pi / 2, pillar_behind, 0.2, 6.5)
    assert float(jnp.min(jnp.abs(turned[0] - 5.5))) < 1e-6  # facing +y, the wall 5.5 m ahead


def test_the_oracles_refuse_a_map_view_or_a_rate_they_would_ignore():
    with pytest.raises(SystemExit, match="--rule gap"):
        oracle_hl.main(["maze", "--view", "map"])
    with pytest.raises(SystemExit, match="with --plan"):
        map_oracle.main(["maze", "--rate", "0.2"])


def test_a_rate_limited_oracle_moves_its_command_towards_the_target_a_step_at_a_time():
    import types
    import jax.numpy as jnp
    hierarchy, trainer = types.SimpleNamespace(), types.SimpleNamespace(jit=lambda f, **_: f,
                                                                _iteration=None)
    trainer.hierarchy, hierarchy.run = hierarchy, None
    evaluation = types.SimpleNamespace(trainer=trainer)
    driven = oracle_hl.with_hl(evaluation, lambda walker: jnp.array([1.0, -1.0]), rate=0.25)
    walker = types.SimpleNamespace(command=jnp.array([0.0, -0.9]), memory=jnp.zeros(0))
    out = driven.trainer.hierarchy.think(None, None, walker)
    assert out.command.tolist() == pytest.approx([0.25, -1.0])
    free = oracle_hl.with_hl(evaluation, lambda walker: jnp.array([1.0, -1.0]))
    assert free.trainer.hierarchy.think(None, None, walker).command.tolist() == [1.0, -1.0]


def test_the_map_oracle_steers_round_a_pillar_and_its_potential_rises_near_one():
    import jax.numpy as jnp
    field = map_oracle.Field(reach=1.5, push=0.6)
    goal, xy = jnp.array([5.0, 0.0]), jnp.zeros(2)
    pillar_left_ahead = jnp.array([[0.8, 0.3]])
    free = map_oracle.desired_direction(xy, goal, jnp.array([[-5.0, -5.0]]), 6.5, field)
    dodged = map_oracle.desired_direction(xy, goal, pillar_left_ahead, 6.5, field)
    assert float(free[1]) == pytest.approx(0.0, abs=1e-6)
    assert float(dodged[1]) < 0.0  # turns right, away from the pillar on its left
    near = map_oracle.potential(jnp.array([0.5, 0.3]), goal, pillar_left_ahead, 6.5, field)
    far = map_oracle.potential(jnp.array([0.5, -1.5]), goal, pillar_left_ahead, 6.5, field)
    assert float(near) > float(far)


def test_the_geodesic_map_goes_round_a_wall_of_pillars_and_is_straight_in_the_open():
    import jax.numpy as jnp
    goal = jnp.array([2.0, 0.0])
    far_away = jnp.array([[-3.5, -3.5]])
    wall = jnp.array([[0.0, y] for y in (-1.2, -0.6, 0.0, 0.6, 1.2)])  # across the way
    open_map = map_oracle.geodesic_map(goal, far_away, 4.0, 0.2, 0.5)
    walled = map_oracle.geodesic_map(goal, wall, 4.0, 0.2, 0.5)
    start = jnp.array([[-2.0, 0.0]])
    straight = float(map_oracle.distance_at(open_map, start, 4.0)[0])
    around = float(map_oracle.distance_at(walled, start, 4.0)[0])
    assert 3.5 < straight < 4.1  # 4 m, less the goal radius, from cell centre to cell centre
    assert around > straight + 0.8  # round the end of the wall
    assert around < map_oracle.FAR
    assert float(map_oracle.distance_at(walled, jnp.array([[0.0, 0.0]]), 4.0)[0]) == map_oracle.FAR
    nearer, farther = map_oracle.distance_at(open_map, jnp.array([[-1.95, 0.05], [-2.0, 0.05]]),
                                             4.0)
    assert nearer < farther  # one cell, two values: moves that end in it do not tie


def test_the_goal_breakdown_bins_start_bearings_and_finds_blocked_lines():
    import math
    from pixels2legs.envs.world import Reason
    goals = np.array([[5.5, 5.5], [5.5, 5.5], [-5.5, 5.5]])
    bearings = goal_bearing.start_bearings(goals, np.array([math.pi / 4, -3 * math.pi / 4, 0.0]))
    np.testing.assert_allclose(np.abs(bearings[:2]), [0.0, math.pi], atol=1e-6)
    assert bearings[2] == pytest.approx(3 * math.pi / 4)  # behind, to the left
    on_line, off_line, on_third = np.array([[2.0, 2.0]]), np.array([[2.0, -2.0]]), np.array(
        [[-2.0, 2.1]])
    pillars = np.stack([on_line, off_line, on_third])
    clear = goal_bearing.line_clear(goals, pillars, 0.2, 0.5, 0.4)
    assert clear.tolist() == [False, True, False]
    reasons = np.array([Reason.GOAL, Reason.COLLISION, Reason.GOAL])
    out = goal_bearing.breakdown(reasons, np.array([9.0, -1.0, 3.0]), bearings, clear)
    assert out["ahead"] == {"episodes": 1, "success": 1, "collisions": 0, "return": 9.0}
    assert out["left"]["return"] is None  # an empty bin has no mean
    assert out["left behind"]["return"] == 1.0  # the mean of -1 and 3
    behind = out["left behind"]["episodes"] + out["right behind"]["episodes"]
    assert behind == 2 and out["left behind"]["success"] == 1  # 3 pi / 4 is behind, to the left
    assert out["line clear"] == {"episodes": 1, "success": 0, "collisions": 1, "return": -1.0}
    assert out["line blocked"] == {"episodes": 2, "success": 2, "collisions": 0, "return": 6.0}
    assert sum(out[name]["episodes"] for name, _, _ in goal_bearing.BINS) == 3


def test_the_ends_of_goal_episodes_give_the_walk_the_gap_left_and_the_angle_to_the_goal():
    from pixels2legs.envs.world import Reason
    nan = [np.nan] * 3
    away = np.array([[0, 0, 1], [1, 0, 0], [1, 1, 0], nan])  # last walk north, goal east
    straight = np.array([[0, 0, 1], [1, 0, 0], [2, 0, 0], [3, 0, 0]])
    walked, left, angle = goal_bearing.path_end(away, np.array([4.0, 1.0]), window=1)
    assert (walked, left, angle) == pytest.approx((2.0, 3.0, 90.0))
    assert goal_bearing.path_end(straight, np.array([5.0, 0.0]), 2) == pytest.approx(
        (3.0, 2.0, 0.0))
    out = goal_bearing.ends(np.array([Reason.COLLISION, Reason.GOAL]), np.array([1.5, 9.0]),
                            np.stack([away, straight]), np.array([[4.0, 1.0], [5.0, 0.0]]), 1)
    assert out["collision"] == {"episodes": 1, "seconds": [1.5] * 3, "walked": [2.0] * 3,
                                "left": [3.0] * 3, "angle": [90.0] * 3}
    assert out["fell"] == {"episodes": 0} and out["goal"]["left"] == [2.0] * 3


def test_an_episode_faces_its_goal_when_its_walk_first_heads_within_30_degrees_of_it():
    west_then_east = np.array([[0, 0, 1], [-1, 0, 0], [-1, 1, 0], [0, 1, 0], [1, 1, 0]])
    goal = np.array([5.0, 1.0])
    assert goal_bearing.facing_seconds(west_then_east, goal, 1, 0.5) == 1.5
    assert np.isnan(goal_bearing.facing_seconds(west_then_east[:3], goal, 1, 0.5))
    standing = np.array([[0, 0, 1], [0, 0, 0], [0, 0, 0]])  # no walk, no heading
    assert np.isnan(goal_bearing.facing_seconds(standing, goal, 1, 0.5))
    out = goal_bearing.facing(np.array([0.0, 3.0, 3.0]), np.array([0.5, np.nan, 4.0]))
    assert out["ahead"] == {"episodes": 1, "faced": 1, "seconds": [0.5] * 3}
    assert out["left behind"]["faced"] == 1 and out["right"] == {"episodes": 0, "faced": 0}


def test_a_collision_is_at_a_wall_or_at_a_pillar_ahead_beside_or_behind_the_heading():
    east = np.array([[0, 0, 1, 0], [1, 0, 0, 0], [2, 0, 0, 0], [np.nan] * 4])
    pillars = np.array([[2.5, 0.0], [-3.0, 0.0]])
    assert goal_bearing.nearest_pillar(east, pillars, 0.2, 5.0) == 0
    assert goal_bearing.nearest_pillar(east, pillars, 0.2, 2.1) is None  # the wall is nearer
    np.testing.assert_allclose(goal_bearing.pillar_bearings(east, np.array([2.0, 0.6])),
                               [16.7, 31.0, 90.0], atol=0.1)
    turned_left = east.copy()
    turned_left[2, 3] = np.pi / 2  # the trunk faces north at the end: the pillar is ahead
    assert goal_bearing.pillar_bearings(turned_left, np.array([2.0, 0.6]))[-1] == 0.0
    out = goal_bearing.hits(np.array([10.0, 45.0, 120.0, np.nan, 20.0, 60.0]),
                            np.array([0.0, 0.2, np.nan, np.nan, 0.0, np.nan]), 30.0)
    assert out == {"wall": 1, "ahead": 2, "beside": 2, "behind": 1, "degrees": [14.0, 45.0, 96.0],
                   "beside never seen": 1, "beside last seen s": [0.2, 0.2, 0.2]}
    assert goal_bearing.hits(np.array([np.nan]), np.array([np.nan]), 30.0) == {
        "wall": 1, "ahead": 0, "beside": 0, "behind": 0, "beside never seen": 0}


def test_each_collision_is_placed_by_its_nearest_pillar_and_when_that_pillar_was_in_view():
    from pixels2legs.envs import tasks
    from pixels2legs.envs.world import Reason
    task = tasks.make("goal")  # 60 degree camera, 4 m range, the lens 0.29 m ahead
    east = np.array([[0, 0, 1, 0], [1, 0, 0, 0], [2, 0, 0, 0], [np.nan] * 4])
    at_wall = east + np.array([4.0, 0, 0, 0])  # ends 0.5 m from the east wall
    paths = np.stack([east, east, at_wall])
    beside = np.array([[2.2, 0.45], [-5.0, -5.0]])  # 64 degrees left at the end
    pillars = np.stack([beside, beside, np.array([[-5.0, -5.0], [-5.0, 5.0]])])
    reasons = np.array([Reason.COLLISION, Reason.GOAL, Reason.COLLISION])
    out = goal_bearing.collision_hits(paths, pillars, reasons, task, 0.1)
    assert {k: out[k] for k in ("wall", "ahead", "beside", "behind")} == {
        "wall": 1, "ahead": 0, "beside": 1, "behind": 0}
    assert out["beside never seen"] == 0 and out["beside last seen s"] == [0.1] * 3


def test_a_pillar_was_last_seen_at_the_last_block_start_that_had_it_in_view_and_in_reach():
    east = np.array([[0, 0, 1, 0], [1, 0, 0, 0], [2, 0, 0, 0], [np.nan] * 4])
    beside = np.array([2.0, 0.6])  # 17 and 31 degrees off, then 90
    assert goal_bearing.last_seen(east, beside, 30.0, 4.0, 0.1) == pytest.approx(0.2)
    assert goal_bearing.last_seen(east, beside, 35.0, 4.0, 0.1) == pytest.approx(0.1)
    # from a lens 0.5 m ahead the pillar lies 22, then 50 degrees off
    assert goal_bearing.last_seen(east, beside, 35.0, 4.0, 0.1, 0.5) == pytest.approx(0.2)
    assert np.isnan(goal_bearing.last_seen(east, beside, 30.0, 1.0, 0.1))  # out of reach
    assert np.isnan(goal_bearing.last_seen(east, np.array([-3.0, 0.0]), 30.0, 4.0, 0.1))


def test_the_walk_to_a_goal_is_the_corner_distance_in_the_open_and_longer_round_pillars():
    import numpy as np
    open_walk = goal_paths.shortest_walks(0, 2, [0.25])[0]
    np.testing.assert_allclose(open_walk, np.hypot(5.5, 5.5) - 0.5, atol=0.05)  # the diagonal
    tight, wide = goal_paths.shortest_walks(40, 4, [0.25, 0.45])
    assert np.all(tight >= open_walk[0] - 0.05) and np.all(wide >= tight)
    assert np.any(wide > tight + 0.1)  # a wider berth costs a longer way somewhere
    fits = goal_paths.summary(np.array([6.0, 8.0]), 10.0, [0.7, 1.0])
    assert fits["fits_at_0.7_m_per_s"] == 0.5 and fits["fits_at_1_m_per_s"] == 1.0


def test_a_robot_that_turns_wide_walks_further_to_a_goal_behind_it_and_a_pillar_makes_it_detour():
    import math
    import jax.numpy as jnp
    goal, none = jnp.array([1.2, 0.0]), jnp.zeros((0, 2))

    def walk(yaw, radius, pillars=none):
        return float(goal_paths.turning_walk(goal, pillars, yaw, 3.0, 0.2, 0.5, 0.25, radius))

    ahead = walk(0.0, 0.5)
    assert 0.6 < ahead < 1.0  # 0.7 m to the goal's disc, straight on
    behind_tight, behind_wide = walk(math.pi, 0.3), walk(math.pi, 1.0)
    assert ahead < behind_tight < behind_wide < 100
    assert walk(0.0, 0.5, jnp.array([[0.55, 0.0]])) > ahead + 0.2  # round a pillar in the way

def test_a_switch_that_goes_where_the_planner_said_has_no_error_and_one_that_drifts_has():
    import numpy as np
    from pixels2legs.learn import walks
    moves = map_oracle.Moves(commands=np.array([[0.0, 0.0], [1.0, 0.0]]),
                             turn=np.zeros(2), ahead=np.array([0.2, 0.5]), left=np.zeros(2))
    schedules = switch_error.schedules_of(moves, np.array([0]), np.array([1]), 3, 2)
    np.testing.assert_array_equal(schedules[0, :, 0], [0, 0, 0, 1, 1])
    warm, steps, horizon = 3, 6, 0.6  # the robot walks +x, then faces +y and walks 0.3 m
    xy = np.zeros((2, warm + steps + 1, 2))
    xy[:, :warm + 1, 0] = np.linspace(0, 0.3, warm + 1)
    xy[:, warm:, 0], xy[:, warm:, 1] = 0.3, np.linspace(0, 0.3, steps + 1)
    xy[1, -1, 1] += 0.1  # the second walk overshoots by 0.1 m
    yaw = np.where(np.arange(warm + steps + 1) >= warm, np.pi / 2, 0.0)[None].repeat(2, 0)
    walked = walks.LatentWalks(commands=np.zeros((2, 2)), xy=xy, yaw=yaw,
                               height=np.full(xy.shape[:2], 0.5))
    position, heading, predicted, upright = switch_error.errors(walked, moves, np.array([1, 1]),
                                                                warm, horizon)
    np.testing.assert_allclose(position, [0.0, 0.1], atol=1e-6)  # float32 prediction
    np.testing.assert_allclose(heading, 0.0, atol=1e-6)
    np.testing.assert_allclose(predicted, 0.3, rtol=1e-6)
    assert upright.all()


def test_the_steady_speed_leaves_out_the_start_from_standing_and_the_turning_walks():
    from pixels2legs.learn import hl_rule, walks
    steps = 10  # over the calibration's 2 s: 0.2 s a step
    second = steps // 2
    ahead = np.zeros((3, steps + 1))
    ahead[:, second:] = np.linspace(0, 1, steps - second + 1) * [[2.0], [1.6], [1.0]]
    yaw = np.zeros((3, steps + 1))
    yaw[0] = np.linspace(0, 1.0, steps + 1)  # the fastest walk turns 1 rad: not straight
    held = walks.LatentWalks(commands=np.eye(3)[:, :2], xy=np.stack([ahead, 0 * ahead], -1),
                             yaw=yaw, height=np.full((3, steps + 1), 0.5))
    moves = map_oracle.moves_of(held)
    seconds = hl_rule.CALIBRATION_SECONDS / 2
    np.testing.assert_allclose(moves.ahead[1:], np.array([1.6, 1.0]) / seconds, rtol=1e-5)
    assert moves.ahead[0] > moves.ahead[1]  # the fastest, but it turns
    assert goal_bound.steady_straight_speed(moves) == pytest.approx(1.6 / seconds, rel=1e-5)
    held.height[1, -1] = 0.1  # the second walk falls: none left but the slowest
    assert goal_bound.steady_straight_speed(map_oracle.moves_of(held)) == pytest.approx(1.0)


def test_a_planners_hold_is_the_hl_output_that_the_rollout_holds_that_long():
    from pixels2legs.learn.rollout import duration_steps
    for hold in (0.1, 0.3, 0.6):
        steps = int(duration_steps(np.float32(map_oracle.hl_output(hold, 0.002)), 50))
        assert steps == round(hold / 0.002)


def test_the_gaits_speed_turn_and_fall_are_its_walk_heading_and_first_low_trunk():
    steps, dt = 1000, 0.002
    position = np.zeros((steps, 3))
    position[:, 0] = np.arange(steps) * dt * 0.8  # 0.8 m/s forward
    position[:, 1] = np.arange(steps) * dt * 0.1  # 0.1 m/s to the left
    position[:, 2] = 0.4
    yaw = np.angle(np.exp(1j * np.arange(steps) * dt * 4.0))  # 4 rad/s, wrapped to (-pi, pi]
    upright = tg_speed.summary((2.5, 0.4, -0.1, 0.0), position, yaw, dt)
    assert upright["frequency"] == 2.5 and upright["turn"] == 0.0 and upright["fell_s"] == -1
    assert upright["speed"] == pytest.approx(0.8, abs=0.002)
    assert upright["drift_late"] == pytest.approx(0.1, abs=0.002)
    assert upright["yaw_1s"] == pytest.approx(4.0, abs=0.01)  # unwrapped past pi
    assert upright["yaw_rate"] == pytest.approx(4.0, abs=0.01)
    position[600:, 2] = 0.1
    assert tg_speed.summary((2.5, 0.4, -0.1, 0.0), position, yaw, dt)["fell_s"] == (
        pytest.approx(1.2))


def test_each_hand_written_hl_gets_its_own_program_and_leaves_the_shared_trainer_alone():
    import types
    import jax.numpy as jnp

    from pixels2legs.learn.evaluation import Evaluation
    base = Evaluation("maze")
    shared_think, shared_episodes = base.trainer.hierarchy.think, base.trainer.episodes
    first = oracle_hl.with_hl(base, lambda walker: jnp.zeros(2))
    second = oracle_hl.with_hl(base, lambda walker: jnp.ones(2), duration=0.5)
    assert base.trainer.hierarchy.think == shared_think
    assert base.trainer.episodes is shared_episodes
    assert first.trainer.episodes is not second.trainer.episodes
    assert first.trainer.iteration is not base.trainer.iteration  # it trains under its HL
    # these command_of ignore the walker, so think runs with one that holds only its memory
    walker = types.SimpleNamespace(memory=jnp.zeros(0))
    assert second.trainer.hierarchy.think(None, None, walker).command.tolist() == [1.0, 1.0]
    assert float(first.trainer.hierarchy.think(None, None, walker).duration) == -1.0


def test_a_wider_camera_is_shown_to_a_copy_of_the_policy_and_changes_what_it_sees():
    import jax

    from pixels2legs.learn.evaluation import Evaluation
    base = Evaluation("maze")
    wide = oracle_hl.with_camera(base, 120.0)
    own, seen = base.trainer.hierarchy.task, wide.trainer.hierarchy.task
    assert (own.config.camera.fov_deg, seen.config.camera.fov_deg) == (60.0, 120.0)
    assert seen.camera.resolution == own.camera.resolution
    env = own.reset(jax.random.key(0))
    assert not np.allclose(own.depth(env), seen.depth(env))


def test_training_the_ll_under_a_rule_starts_from_the_checkpoint_with_only_the_ll_trainable(runs):
    from pixels2legs.learn import checkpoints
    from pixels2legs.learn.evaluation import Evaluation
    trainer = Evaluation(str(runs["maze"])).trainer
    saved = checkpoints.restore(runs["maze"])
    state = ll_under_rule.first_state(trainer, str(runs["maze"]))
    assert int(state.iteration) == 0 and int(saved["iteration"]) == 2
    np.testing.assert_array_equal(state.theta, trainer.ravel(saved["params"]))
    only_ll = np.asarray(trainer.per_level(saved["params"], 0.0, 1.0)) > 0
    np.testing.assert_array_equal(state.trainable, only_ll)
    assert 0 < only_ll.sum() < only_ll.size
    resumed = ll_under_rule.first_state(trainer, "ignored", resume_from=runs["maze"])
    assert int(resumed.iteration) == 2


def test_a_kept_run_restores_its_latest_checkpoint_and_leaves_the_older_ones_and_logs(runs,
                                                                                    tmp_path):
    from pixels2legs.learn import checkpoints
    source = tmp_path / "source"
    shutil.copytree(runs["maze"], source)
    assert (source / "checkpoints" / "1").is_dir()  # the fixture saved every iteration
    (source / "tb").mkdir(exist_ok=True)
    dest = tmp_path / "kept"
    (dest / "checkpoints" / "0").mkdir(parents=True)  # an older copy's checkpoint goes
    (dest / "evaluation-0-seed1.json").write_text("{}")  # a scoring of the copy stays
    (dest / "evaluation-2.json").write_text("{}")  # unless the run has its own of that name
    (source / "evaluation-2.json").write_text('{"iteration": 2}')
    kept = keep_run.keep(source, dest)
    assert kept == [dest / "checkpoints" / "2"]
    assert (dest / "evaluation-0-seed1.json").read_text() == "{}"
    assert json.loads((dest / "evaluation-2.json").read_text()) == {"iteration": 2}
    assert not (dest / "tb").exists() and not list(dest.glob("*.png"))
    assert (dest / checkpoints.CONFIG_FILE).is_file() and (dest / "progress.csv").is_file()
    saved, original = checkpoints.restore(dest), checkpoints.restore(runs["maze"])
    assert int(saved["iteration"]) == 2
    for kept_leaf, leaf in zip(jax.tree.leaves(saved), jax.tree.leaves(original)):
        np.testing.assert_array_equal(np.asarray(kept_leaf), np.asarray(leaf))


def test_ll_turns_counts_each_way_over_the_window_from_each_start_phase(runs, capsys):
    turned = np.array([0.5, -0.4, 0.1, -2.0])
    assert ll_turns.summary(turned, 0.0) == {
        "phase": 0.0, "commands": 4, "left": 1, "right": 2, "most_left_rad": 0.5,
        "most_right_rad": 2.0, "mean_rad": pytest.approx(-0.45)}
    ll_turns.main([str(runs["maze"]), "--seconds", "0.1", "--after", "0.05", "--grid", "2",
                   "--phases", "0", "3.14"])
    lines = [json.loads(x) for x in capsys.readouterr().out.splitlines() if x.startswith("{")]
    assert [x["phase"] for x in lines] == [0.0, 3.14] and lines[0]["commands"] == 4
    assert lines[0]["window_s"] == [0.05, 0.1] and np.isfinite(lines[1]["mean_rad"])
    with pytest.raises(SystemExit):
        ll_turns.main([str(runs["maze"]), "--seconds", "1", "--after", "1"])


def test_the_memory_ablation_scores_a_memory_run_with_its_matrix_at_zero(runs, tmp_path):
    from conftest import error_of, train_cli
    from pixels2legs.learn import checkpoints
    run_dir = train_cli(tmp_path / "memory", "--task", "cliff", "--hl-memory", "--iterations",
                        "1", "--init-from", str(runs["cliff"] / "checkpoints" / "1"))
    params = checkpoints.restore(run_dir)["params"]
    assert np.any(params["high"]["ConvFeatures_0"]["memory"]["kernel"])  # it trained
    ablated = memory_ablation.without_memory(params)
    assert not np.any(ablated["high"]["ConvFeatures_0"]["memory"]["kernel"])
    np.testing.assert_array_equal(ablated["low"]["kernel"], params["low"]["kernel"])
    trained, zero = memory_ablation.ablate(str(run_dir), 2, 5)
    assert (trained["memory"], zero["memory"]) == ("trained", "U = 0")
    assert trained["episodes"] == zero["episodes"] == 2 and zero["world_seed"] == 5
    assert "has no HL memory to take away" in error_of(memory_ablation.main,
                                                        [str(runs["cliff"]), "--episodes", "2"])


def test_the_signal_share_is_the_directions_own_variance_against_the_worlds():
    rng = np.random.default_rng(0)
    noise = rng.normal(0, 2.0, (400, 64))
    assert abs(ars_signal.signal_share(noise)) < 0.01  # the worlds alone: no signal
    effect = rng.normal(0, 1.0, (400, 1))  # each direction's own mean difference
    assert ars_signal.signal_share(effect + noise) == pytest.approx(1 / 5, abs=0.03)
    low, high = ars_signal.bootstrap(effect + noise, draws=200)
    assert low < 0.2 < high


def test_the_gradient_cosine_grows_with_the_population_and_is_zero_without_signal():
    assert ars_signal.gradient_cosine(0.0, 1024, 3, 3000) == 0.0
    assert ars_signal.gradient_cosine(-0.01, 1024, 3, 3000) == 0.0
    # N rho / (N rho + P) with every world pure signal: 100 / (100 + 300)
    assert ars_signal.gradient_cosine(1.0, 100, 5, 300) == pytest.approx(0.5)
    cosines = [ars_signal.gradient_cosine(0.01, n, e, 3000) for n, e in ars_signal.POPULATIONS]
    assert cosines == sorted(cosines) and cosines[-1] < 0.2


def test_the_gpu_figures_train_at_the_solving_config_with_each_settings_options():
    figure_args = common.parser("a figure", cpu_study=True).parse_args([])
    assert (figure_args.minutes, figure_args.iterations) == (15.0, 240)
    assert common.parser("solve").parse_args([]).minutes == 10.0  # solve.py's ten minutes
    gpu = argparse.Namespace(profile="", args=figure_args)
    argv = [*common.Experiment.config.fget(gpu), "--task", "maze", "--latent-dim", "4"]
    config = options.config_from_args(sweep.parse_args(argv))
    assert (config.task, config.policy.latent_dim, config.iterations) == ("maze", 4, 240)
    assert (config.ars.directions, config.ars.top, config.ars.episodes) == (32, 16, 1)


def test_turn_statistics_find_short_decisions_in_sharp_turns_and_their_spread():
    def episode():  # 8 blocks straight, a decision every 4; then a tight arc, one every 2
        straight = [(0.1 * i, 0.0, float(i % 4 == 0)) for i in range(8)]
        arc = [(0.8 + 0.3 * np.sin(a), 0.3 - 0.3 * np.cos(a), float(i % 2 == 0))
               for i, a in enumerate(np.linspace(0.0, np.pi, 13))]
        return np.array(straight + arc)
    run = argparse.Namespace(path=np.array([[episode(), episode()]]))
    turns = trajectories.turn_statistics(run, grid=50)
    assert turns["decisions"] == 16  # 2 straight and 6 arc spans per episode
    assert turns["mean_duration_sharp_half"] < turns["mean_duration_gentle_half"]
    assert turns["pearson"] < 0
    assert turns["duration_percentiles_5_50_95"] == [100.0, 100.0, 200.0]


def test_a_latent_grids_summary_counts_the_turns_each_way_and_the_falls():
    rows = [{"forward_m": f, "turn_rad": t, "min_height_m": h}
            for f, t, h in [(0.1, -0.9, 0.38), (0.5, 0.4, 0.38), (0.3, -0.2, 0.1),
                            (0.2, -0.31, 0.3)]]
    s = latent_space.summary(rows)
    assert s["turns_over_0.3_rad"] == {"left": 1, "right": 2}
    assert (s["forward_m"], s["turn_rad"], s["fell"]) == ([0.1, 0.5], [-0.9, 0.4], 1)


def test_the_latent_grid_of_a_checkpoint_needs_a_name_for_its_figure(capsys):
    with pytest.raises(SystemExit):
        latent_space.main(["--checkpoint", "some/run"])
    assert "--checkpoint and --name go together" in capsys.readouterr().err


def test_turning_first_overrules_the_hl_only_while_the_goal_is_further_off_than_the_limit():
    import jax.numpy as jnp

    from pixels2legs.learn import policy
    out = policy.HighOutput(jnp.array([0.3, 0.1]), jnp.float32(0.5), jnp.zeros(0))
    right, left = (-0.6, -0.8), (1.0, -0.4)
    kept = oracle_hl.turn_first(out, 0.9, 1.0, right, left)
    assert np.allclose(kept.command, [0.3, 0.1]) and float(kept.duration) == 0.5
    for bearing, turn in ((2.5, left), (-1.2, right)):
        overruled = oracle_hl.turn_first(out, bearing, 1.0, right, left)
        assert np.allclose(overruled.command, turn) and float(overruled.duration) == -1.0


def test_the_flank_reflex_turns_away_from_the_nearest_pillar_beside_and_not_from_one_in_view():
    import jax.numpy as jnp

    from pixels2legs.learn import policy
    half, east = math.radians(30), jnp.zeros(2)
    side = functools.partial(oracle_hl.flank_side, east, 0.0, view_half=half, reach=0.8)
    assert float(side(jnp.array([[0.3, 0.5], [9.0, 9.0]]))) == 1.0  # 59 degrees left
    assert float(side(jnp.array([[0.3, 0.5], [0.0, -0.4]]))) == -1.0  # the nearer, right
    assert float(side(jnp.array([[0.6, 0.1]]))) == 0.0  # in view
    assert float(side(jnp.array([[-0.3, 0.5]]))) == 0.0  # behind the side
    assert float(side(jnp.array([[0.3, 0.9]]))) == 0.0  # out of reach
    north = oracle_hl.flank_side(east, math.pi / 2, jnp.array([[0.5, 0.3]]), half, 0.8)
    assert float(north) == -1.0  # the trunk faces north: east of it is its right
    out = policy.HighOutput(jnp.array([0.3, 0.1]), jnp.float32(0.5), jnp.zeros(0))
    right, left = (-0.6, -0.8), (1.0, -0.4)
    assert np.allclose(oracle_hl.flank_reflex(out, 1.0, right, left).command, right)
    assert np.allclose(oracle_hl.flank_reflex(out, -1.0, right, left).command, left)
    kept = oracle_hl.flank_reflex(out, 0.0, right, left)
    assert np.allclose(kept.command, [0.3, 0.1]) and float(kept.duration) == 0.5


def test_turning_first_needs_the_robot_frame():
    world_frame = argparse.Namespace(config=argparse.Namespace(task_frame="world"))
    with pytest.raises(SystemExit, match="robot frame"):
        oracle_hl.with_turn_first(world_frame, 1.0)


def shared_sweep(experiment, minutes: str = "10") -> Path:
    """Another figure's finished sweep, ``scratch`` and ``frozen`` variants of the maze at this
    study's config for seeds 0, 1 and 2, capped at ``minutes`` and 5 iterations, scored."""
    sweep_dir = experiment.work.parent / "other" / "maze"
    argv = ["--seeds", *common.SEEDS, *experiment.config, "--task", "maze", "--variant=scratch=",
            "--variant=frozen=--ll-from goal", "--eval-episodes", "256", "--out", str(sweep_dir)]
    (sweep_dir / common.COMMAND_FILE).parent.mkdir(parents=True)
    (sweep_dir / common.COMMAND_FILE).write_text(f"python -m pixels2legs.sweep {shlex.join(argv)}"
                                                 f" --minutes {minutes}\n")
    (sweep_dir / common.sweep.SWEEP_FILE).write_text(json.dumps({"eval_episodes": 256}))
    configs, labels = common.sweep.member_configs(argv), ["scratch"] * 3 + ["frozen"] * 3
    rows = []
    for config, label in zip(configs, labels):
        member = sweep_dir / common.members.MEMBERS_DIR / f"seed{config.seed}-{label}"
        member.mkdir(parents=True)
        (member / "config.json").write_text(json.dumps(config.to_dict()))
        rows.append({"member": member.name, "seed": config.seed, "variant": label,
                     "iterations": 5, "mean_return": config.seed + 10 * (label == "frozen"),
                     "success_rate": 0})
    common.progress.write_rows(sweep_dir / common.members.RESULTS_FILE, rows, list(rows[0]))
    common.progress.write_rows(sweep_dir / common.members.UNTRAINED_FILE,
                               [{k: r[k] for k in ("seed", "variant", "mean_return")}
                                for r in rows], ["seed", "variant", "mean_return"])
    return sweep_dir


def test_a_setting_that_another_figures_sweep_trained_alike_is_taken_from_it(make_experiment,
                                                                              monkeypatch):
    experiment = make_experiment(cpu=False)  # a cap of 10 minutes or 5 iterations
    shared_sweep(experiment)
    monkeypatch.setattr(experiment, "run_sweep", lambda argv: pytest.fail("trained again"))
    monkeypatch.setattr(experiment, "curves", lambda *args: None)
    results = experiment.compare("maze", {"hrl": ["--task", "maze"]}, "t")
    assert results["hrl"]["eval_return_per_seed"] == [0.0, 1.0, 2.0]  # scratch, not frozen
    assert experiment.commands[-1].endswith("(its members seed0-scratch, seed1-scratch, "
                                            "seed2-scratch)")
    assert "--variant=scratch=" in experiment.commands[-1]
    kept = common.progress.read_rows(experiment.results / "maze-hrl-untrained.csv")
    assert [(r["seed"], r["variant"]) for r in kept] == [("0", "scratch"), ("1", "scratch"),
                                                         ("2", "scratch")]
    assert not (experiment.work / "maze-hrl").exists()


def test_a_settings_summary_names_the_cards_that_trained_its_seeds(make_experiment):
    experiment = make_experiment(cpu=False)
    sweep_dir = shared_sweep(experiment)
    runs = sorted((sweep_dir / common.members.MEMBERS_DIR).glob("seed*-scratch"))
    for run, card in zip(runs, ["NVIDIA H100 80GB HBM3", "NVIDIA H200", "NVIDIA H100 80GB HBM3"]):
        (run / common.progress.SUMMARY_FILE).write_text(json.dumps({"device": card}))
    assert common.summary(runs)["trained_on"] == ["NVIDIA H100 80GB HBM3", "NVIDIA H200"]
    (runs[1] / common.progress.SUMMARY_FILE).unlink()  # a run killed before its first summary
    assert common.summary(runs)["trained_on"] == ["NVIDIA H100 80GB HBM3"]
    both = {"device": "NVIDIA H100 80GB HBM3", "devices": ["NVIDIA H200", "NVIDIA H100 80GB HBM3"]}
    (runs[2] / common.progress.SUMMARY_FILE).write_text(json.dumps(both))  # resumed on an H100
    assert common.summary(runs)["trained_on"] == ["NVIDIA H100 80GB HBM3", "NVIDIA H200"]


@pytest.mark.parametrize("change", ["another cap", "another task", "not scored"])
def test_a_sweep_that_trained_otherwise_or_is_unfinished_is_not_shared(make_experiment,
                                                                       monkeypatch, change):
    experiment = make_experiment(cpu=False)
    sweep_dir = shared_sweep(experiment, minutes="20" if change == "another cap" else "10")
    if change == "not scored":
        (sweep_dir / common.members.RESULTS_FILE).unlink()
    task = "cliff" if change == "another task" else "maze"
    ran = []
    monkeypatch.setattr(experiment, "run_sweep", ran.append)
    with pytest.raises(SystemExit):  # the fake sweep trains nothing: the call ends
        experiment.seeds("maze-hrl", ["--task", task])
    assert ran and "--out" in ran[0]


def test_gpu_hl_periods_are_held_variants_of_one_program_and_period_1_a_sweep_beside(
        make_experiment, monkeypatch):
    experiment = make_experiment(cpu=False)
    asked = {}

    def finished_seeds(label, options):  # finished sweeps of two seeds, without training them
        asked[label] = options
        variants = [o.split("=")[1] for o in options if o.startswith("--variant=")] or [None]
        names = {f"seed{s}-{common.slug(v or '')}": v for v in variants for s in (0, 1)}
        rows = "".join(f"{n},{s},{v or ''},{s},0,5\n" for n, v in names.items()
                       for s in [int(n[4])])
        for table in (common.members.RESULTS_FILE, common.members.UNTRAINED_FILE):
            path = experiment.work / label / table
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(f"member,seed,variant,mean_return,success_rate,iterations\n{rows}")
        return [experiment.work / label / common.members.MEMBERS_DIR / n for n in sorted(names)]

    monkeypatch.setattr(experiment, "seeds", finished_seeds)
    drawn = {}
    monkeypatch.setattr(experiment, "curves", lambda file, groups, title: drawn.update(groups))
    results = hl_period.one_program(experiment, ["1", "50", "variable"], "goal-1-50-variable", "t")
    assert asked == {"goal-1-50-variable": ["--task", "goal", "--variant=HL period 50=--hl-hold 50",
                                            "--variant=HL period variable="],
                     "goal-HL-period-1": ["--task", "goal", "--hl-period", "1"]}
    assert list(results) == list(drawn) == ["HL period 1", "HL period 50", "HL period variable"]
    assert [d.name for d in drawn["HL period 50"]] == ["seed0-HL-period-50", "seed1-HL-period-50"]
    assert results["HL period 1"]["eval_return_per_seed"] == [0.0, 1.0]
    assert (experiment.results / "goal-1-50-variable-HL-period-1-results.csv").exists()
    assert (experiment.results / "goal-1-50-variable-results.csv").exists()
    asked.clear()
    hl_period.one_program(experiment, ["1"], "goal-1", "t")  # no held period: a sweep alone
    assert asked == {"goal-HL-period-1": ["--task", "goal", "--hl-period", "1"]}
    asked.clear()
    hl_period.one_program(experiment, ["1", "300"], "cliff-1-300", "t", task="cliff")
    assert asked == {"cliff-1-300": ["--task", "cliff", "--variant=HL period 300=--hl-hold 300"],
                     "cliff-HL-period-1": ["--task", "cliff", "--hl-period", "1"]}


def test_goal_bound_with_no_episodes_measures_the_lls_grid_of_any_task_and_drives_nothing(
        monkeypatch, capsys):
    class Cliff:  # a checkpoint of another task: `on("goal")` would refuse it
        def on(self, *args, **kwargs):
            raise AssertionError("the grid alone needs no goal arena")

    monkeypatch.setattr(goal_bound, "Evaluation", lambda checkpoint: Cliff())
    monkeypatch.setattr(goal_bound, "grid_summary",
                        lambda evaluation, scale: {"command_scale": scale, "upright": 121})
    goal_bound.main(["run/checkpoints/232", "--episodes", "0", "--scales", "1", "2"])
    lines = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [line["command_scale"] for line in lines] == [1.0, 2.0]
    assert lines[0]["checkpoint"] == "run/checkpoints/232"
    with pytest.raises(SystemExit):
        goal_bound.main(["run", "--episodes", "-1"])
    assert "must be 0 (the grid alone) or more" in capsys.readouterr().err
