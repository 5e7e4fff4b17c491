"""The horizon curriculum (pixels2legs.learn.curriculum) and the XLA option sets (xla_options).

Pure tests of ``Curriculum`` and ``survived_share``, then one tiny cliff run of 200-step
episodes whose horizon starts at 50 and always grows (50, 100, 200), shared by the end-to-end
tests: the logged horizons, resuming at the checkpointed horizon, old checkpoints without one,
and a cut episode earning what a 50-step episode earns. Two programs compile in all.
"""

import json
import shutil

import jax
import jax.numpy as jnp
import numpy as np
import orbax.checkpoint as ocp
import pytest

from pixels2legs.apps import train
from pixels2legs.learn import checkpoints, progress, runs, trainer, xla_options
from pixels2legs.envs.world import Reason
from pixels2legs.learn.curriculum import Curriculum, survived_share

LIVED = [Reason.RUNNING, Reason.TIME_LIMIT, Reason.GOAL]
DIED = [r for r in Reason if r not in LIVED]


@pytest.mark.parametrize("start, max_steps, first", [(None, 1000, 1000), (1, 1000, 50),
                                                     (120, 1000, 150), (150, 1000, 150),
                                                     (120, 130, 130), (5000, 1000, 1000)])
def test_the_first_horizon_is_whole_blocks_capped_at_the_episode(start, max_steps, first):
    assert Curriculum(start=start).first(max_steps, block=50) == first


@pytest.mark.parametrize("growth, horizon, longer", [(2.0, 50, 100), (2.0, 150, 300),
                                                     (1.1, 50, 100), (1.5, 150, 250),
                                                     (2.0, 800, 1000), (2.0, 1000, 1000)])
def test_the_horizon_grows_to_whole_blocks_up_to_the_episode(growth, horizon, longer):
    grow = jax.jit(Curriculum(start=50, growth=growth).next, static_argnums=(2, 3))
    result = grow(jnp.int32(horizon), jnp.float32(1.0), 1000, 50)
    assert result.dtype == jnp.int32 and int(result) == longer


def test_the_horizon_grows_only_at_the_survival_share():
    c = Curriculum(start=50, survival=0.7)
    seven_of_ten = survived_share(jnp.array([Reason.RUNNING] * 7 + [Reason.FELL] * 3))
    assert int(c.next(100, seven_of_ten, 1000, 50)) == 200  # exactly at the share
    assert int(c.next(100, jnp.float32(0.69), 1000, 50)) == 100
    assert int(Curriculum().next(1000, jnp.float32(1.0), 1000, 50)) == 1000  # whole episodes


def test_an_exact_multiple_of_the_block_is_not_rounded_up():
    grow = jax.jit(Curriculum(start=10, growth=1.1).next, static_argnums=(2, 3))
    assert int(grow(jnp.int32(100), jnp.float32(1.0), 1000, 10)) == 110


@pytest.mark.parametrize("kwargs, message", [
    (dict(start=0), "horizon start 0 must be at least 1 LL step"),
    (dict(survival=0.0), "horizon survival 0.0 must lie in (0, 1]"),
    (dict(survival=1.5), "horizon survival 1.5 must lie in (0, 1]"),
    (dict(growth=1.0), "horizon growth 1.0 must be above 1")])
def test_bad_curricula_are_refused(kwargs, message):
    with pytest.raises(ValueError) as info:
        Curriculum(**kwargs)
    assert str(info.value) == message


def test_running_time_limit_and_goal_count_as_lived():
    for reason in LIVED:
        assert float(survived_share(jnp.full((2, 3), reason))) == 1.0
    for reason in DIED:
        assert float(survived_share(jnp.full((2, 3), reason))) == 0.0
    mixed = jnp.array([*LIVED, *DIED]).reshape(1, -1)
    assert float(survived_share(mixed)) == pytest.approx(len(LIVED) / len(Reason))


def test_xla_option_sets_apply_on_gpus_only(monkeypatch):
    for name, options in xla_options.SETS.items():
        assert xla_options.compiler_options(name, platform="cpu") == {}
        assert xla_options.compiler_options(name, platform="gpu") == options
    xla_options.compiler_options("loop-graphs", platform="gpu").clear()  # a copy
    assert xla_options.SETS["loop-graphs"]
    assert xla_options.compiler_options() == {}  # this machine's CPU
    with pytest.raises(ValueError, match="unknown XLA option set 'fast'; choose one of xla, "):
        xla_options.compiler_options("fast", platform="gpu")
    on_gpu = xla_options.compiler_options
    monkeypatch.setattr(trainer.xla_options, "compiler_options",
                        lambda name: on_gpu(name, platform="gpu"))
    built = trainer.Trainer(trainer.TrainConfig(max_steps=50), xla="loop-graphs-all")
    assert built.compiler_options == xla_options.SETS["loop-graphs-all"]


def test_an_unknown_xla_option_set_is_refused_on_a_cpu_too():
    with pytest.raises(ValueError, match="unknown XLA option set 'fast'"):
        xla_options.compiler_options("fast", platform="cpu")


# --- a tiny cliff run with the curriculum -------------------------------------------------------

TINY = ["--task", "cliff", "--directions", "2", "--top", "1", "--episodes", "1",
        "--checkpoint-every", "1"]
GROWING = [*TINY, "--max-steps", "200", "--horizon-start", "50", "--horizon-survival", "0.01"]


def rows_of(run_dir):
    return progress.read_rows(run_dir / progress.CSV_FILE)


def horizons(run_dir):
    return [int(r["horizon"]) for r in rows_of(run_dir)]


def params_of(run_dir, iteration=None):
    tree = checkpoints.restore(run_dir, iteration)["params"]
    return np.concatenate([np.ravel(x) for x in jax.tree.leaves(tree)])


@pytest.fixture(scope="module")
def grown(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("curriculum") / "grown"
    train.main(["--run-dir", str(run_dir), *GROWING, "--iterations", "3"])
    return run_dir


def test_the_horizon_doubles_each_iteration_up_to_the_episode(grown):
    config = json.loads((grown / checkpoints.CONFIG_FILE).read_text())
    assert config["curriculum"] == {"start": 50, "survival": 0.01, "growth": 2.0}
    assert horizons(grown) == [50, 100, 200]
    assert all(0 < float(r["mean_length"]) <= int(r["horizon"]) for r in rows_of(grown))
    # a checkpoint holds the horizon of the iteration after it
    assert [int(checkpoints.restore(grown, i)["horizon"]) for i in (1, 2, 3)] == [100, 200, 200]


def test_a_resumed_run_continues_at_the_checkpointed_horizon(grown, tmp_path):
    split = tmp_path / "split"
    train.main(["--run-dir", str(split), *GROWING, "--iterations", "1"])
    assert int(runs.resume(split, None).state.horizon) == 100
    train.main(["--resume", str(split), "--iterations", "3"])
    assert horizons(split) == [50, 100, 200]
    assert params_of(split).tobytes() == params_of(grown).tobytes()
    killed = tmp_path / "killed"  # killed after logging iteration 3, before its checkpoint
    shutil.copytree(grown, killed)
    shutil.rmtree(killed / checkpoints.CHECKPOINT_DIR / "3")
    assert int(runs.resume(killed, None).state.horizon) == 200
    train.main(["--resume", str(killed)])
    assert horizons(killed) == [50, 100, 200]
    assert params_of(killed).tobytes() == params_of(grown).tobytes()


def test_a_checkpoint_without_a_horizon_resumes_whole_episodes(grown, tmp_path):
    tree = checkpoints.restore(grown)
    del tree["horizon"]
    old = tmp_path / "old"
    mgr = checkpoints.manager(old)
    mgr.save(3, args=ocp.args.StandardSave(tree))
    mgr.wait_until_finished()
    restored = checkpoints.restore(old)
    assert "horizon" not in restored
    program = runs.resume(grown, None).trainer
    state = checkpoints.state_from_tree(restored, program.ravel, max_steps=200)
    assert state.horizon.dtype == jnp.int32 and int(state.horizon) == 200
    assert int(state.iteration) == 3


def test_an_episode_cut_at_the_horizon_earns_what_a_short_episode_earns(grown, tmp_path):
    """Iteration 1 at horizon 50 of 200-step episodes is iteration 1 of 50-step episodes:
    the same returns and lengths, hence the same ARS step (the same Hierarchy.run keys)."""
    short = tmp_path / "short"
    train.main(["--run-dir", str(short), *TINY, "--max-steps", "50", "--iterations", "1"])
    cut, whole = rows_of(grown)[0], rows_of(short)[0]
    assert int(whole["horizon"]) == 50 and float(cut["mean_length"]) == 50.0
    for column in ("mean_return", "max_return", "mean_length", "env_steps"):
        assert float(cut[column]) == pytest.approx(float(whole[column]), rel=1e-6), column
    assert float(cut["time_limit"]) == 0.0 and float(whole["time_limit"]) == 1.0
    np.testing.assert_allclose(params_of(grown, 1), params_of(short, 1), rtol=1e-6, atol=1e-7)


def one_line_error(argv):
    with pytest.raises(SystemExit) as info:
        train.main(argv)
    message = str(info.value.code)
    assert "\n" not in message
    return message


def test_bad_curriculum_flags_give_one_line_errors(tmp_path):
    run = ["--run-dir", str(tmp_path / "x"), *TINY]
    assert "horizon start 0 must be at least 1" in one_line_error([*run, "--horizon-start", "0"])
    assert "horizon survival 2.0 must lie in (0, 1]" in one_line_error(
        [*run, "--horizon-survival", "2"])
    assert "horizon growth 0.5 must be above 1" in one_line_error(
        [*run, "--horizon-growth", "0.5"])
    assert "scan unroll 0 must be at least 1" in one_line_error([*run, "--unroll", "0"])
    assert "drop --horizon-start" in one_line_error(
        ["--resume", str(tmp_path), "--horizon-start", "100"])
    assert not (tmp_path / "x").exists()


def test_the_cpu_notice_costs_the_default_config_and_names_a_quick_config():
    notice = train.cpu_notice(trainer.TrainConfig(), trainer.TrainConfig().ars.population * 3)
    assert notice.startswith("pixels2legs.train: no GPU found") and "\n" not in notice
    assert f"up to {6144 * 6000 / train.CPU_STEPS_PER_S / 60:.0f} min an iteration" in notice
    quick = train.config_from_args(train.parse_args(train.CPU_QUICK_LOOK.split()))
    assert quick.ars.directions * 2 * quick.ars.episodes * quick.max_steps < 1e5
