"""The optimizer seam (pixels2legs.learn.optimizers): strategies behind init / ask / tell.

Pure tests on a quadratic (Adam climbs it; a third strategy defined here is one class and one
registry line), the checkpoint of a strategy's own arrays, the trainer cache, and one tiny Adam
run on the cliff that is killed and resumed to the same parameters and moments.
"""

import shutil

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from pixels2legs.apps import train
from pixels2legs.learn import adam, ars, checkpoints, optimizers, runs, trainer

OPTIMUM = jnp.array([1.0, -2.0, 0.5, 3.0, -1.0, 0.0, 2.0, -0.5])
CONFIG = ars.ARSConfig(directions=16, top=8, step_size=0.05, noise=0.05, episodes=1)


def quadratic(theta):
    return -jnp.sum((theta - OPTIMUM) ** 2, axis=-1)


def climb(strategy, iterations):
    state = strategy.init(jnp.zeros(8), jax.random.key_data(jax.random.key(0)), obs_dim=1)

    def one(state, _):
        population, deltas, state = strategy.ask(state)
        return strategy.tell(state, deltas, quadratic(population)), None

    return jax.jit(lambda s: jax.lax.scan(one, s, length=iterations)[0])(state)


class SignStep(ars.ARS):
    """A strategy of this test: the sign of ARS's gradient estimate, with a step counter."""

    def step_state(self, theta):
        return {"steps": jnp.zeros((), jnp.int32)}

    def step(self, gradient, step_size, state):
        steps = state.step_state["steps"] + 1
        return step_size * jnp.sign(gradient), state.replace(step_state={"steps": steps})


@pytest.fixture
def sign_registered():
    optimizers.STRATEGIES["sign"] = SignStep
    yield
    del optimizers.STRATEGIES["sign"]


def test_adam_on_the_ars_gradient_climbs_a_quadratic():
    final = climb(optimizers.make(ars.ARSConfig(**{**vars(CONFIG), "optimizer": "adam"})), 400)
    assert float(jnp.linalg.norm(final.theta - OPTIMUM)) < 0.1 * float(jnp.linalg.norm(OPTIMUM))
    assert set(final.step_state) == {"mu", "nu"}
    assert float(jnp.abs(final.step_state["nu"]).min()) > 0


def test_the_v2t_strategy_is_the_module_step_and_keeps_no_arrays():
    strategy = optimizers.make(CONFIG)
    state = strategy.init(jnp.zeros(8), jax.random.key_data(jax.random.key(1)), obs_dim=1)
    population, deltas, asked = strategy.ask(state)
    by_strategy = strategy.tell(asked, deltas, quadratic(population))
    by_module = ars.tell(CONFIG, asked, deltas, quadratic(population))
    assert type(strategy) is ars.ARS and state.step_state == {}
    np.testing.assert_array_equal(by_strategy.theta, by_module.theta)


def test_a_new_strategy_is_one_class_and_one_registry_line(sign_registered):
    config = ars.ARSConfig(**{**vars(CONFIG), "optimizer": "sign", "step_size": 0.01})
    assert "sign" in optimizers.names() and isinstance(optimizers.make(config), SignStep)
    final = climb(optimizers.make(config), 300)
    assert int(final.step_state["steps"]) == 300
    assert float(jnp.linalg.norm(final.theta - OPTIMUM)) < 0.2 * float(jnp.linalg.norm(OPTIMUM))
    shape = trainer.TrainConfig(ars=ars.ARSConfig(directions=2, top=1, episodes=1,
                                                  optimizer="sign"), max_steps=50)
    assert isinstance(trainer.Trainer(shape).strategy, SignStep)


def test_an_unknown_optimizer_is_refused_naming_the_choices():
    with pytest.raises(ValueError, match="unknown optimizer 'sgd'; choose one of ars, adam"):
        trainer.TrainConfig(ars=ars.ARSConfig(optimizer="sgd"))


def test_a_checkpoint_before_the_seam_gives_adam_its_moments_back():
    theta = jnp.arange(3.0)
    strategy = adam.Adam(CONFIG)
    tree = {"params": {"w": np.asarray(theta)}, "trainable": np.ones(3, bool),
            "obs": {"count": np.zeros(1), "mean": np.zeros(1), "m2": np.zeros(1)},
            "obs_frozen": np.zeros(1, bool), "key": np.zeros(2, np.uint32),
            "iteration": np.int32(4), "mu": np.full(3, 0.5), "nu": np.full(3, 0.25)}
    ravel = lambda params: jnp.asarray(params["w"], jnp.float32)  # noqa: E731
    restored = checkpoints.state_from_tree(tree, ravel, max_steps=100, strategy=strategy)
    assert restored.step_state["mu"].tolist() == [0.5] * 3
    assert restored.step_state["nu"].tolist() == [0.25] * 3
    as_ars = checkpoints.state_from_tree(tree, ravel, max_steps=100, strategy=ars.ARS(CONFIG))
    assert as_ars.step_state == {}


def test_the_ll_noise_scale_lands_on_the_lls_coordinates_only():
    config = trainer.TrainConfig(ars=ars.ARSConfig(directions=2, top=1, episodes=1),
                                 max_steps=50, ll_noise_scale=0.25)
    program = trainer.Trainers(size=1).get(config)
    scale = program.unravel(runs.fresh_state(config, program).noise_scale)
    values = {level: set(np.concatenate([np.ravel(x) for x in jax.tree.leaves(scale[level])]))
              for level in ("high", "low")}
    assert values == {"high": {1.0}, "low": {0.25}}


def test_the_trainer_cache_keeps_recent_shapes_and_lets_go():
    cache = trainer.Trainers(size=1)
    small = trainer.TrainConfig(ars=ars.ARSConfig(directions=2, top=1, episodes=1), max_steps=50)
    first = cache.get(small)
    assert cache.get(trainer.TrainConfig(**{**vars(small), "seed": 5})) is first
    cache.get(trainer.TrainConfig(**{**vars(small), "max_steps": 60}))
    assert cache.get(small) is not first  # evicted by the other shape
    cache.clear()
    assert cache.get(small) is not first


ADAM_RUN = ["--task", "cliff", "--directions", "2", "--top", "1", "--episodes", "1",
            "--max-steps", "50", "--checkpoint-every", "1", "--optimizer", "adam"]


def test_a_killed_adam_run_resumes_its_moments(tmp_path):
    whole, killed = tmp_path / "whole", tmp_path / "killed"
    train.main(["--run-dir", str(whole), *ADAM_RUN, "--iterations", "3"])
    shutil.copytree(whole, killed)
    shutil.rmtree(killed / checkpoints.CHECKPOINT_DIR / "3")
    resumed = runs.resume(killed, None)
    assert isinstance(resumed.trainer.strategy, adam.Adam) and int(resumed.state.iteration) == 2
    assert float(jnp.abs(resumed.state.step_state["nu"]).max()) > 0
    train.main(["--resume", str(killed)])
    for name in ("params", "step_state"):
        saved = [checkpoints.restore(d)[name] for d in (whole, killed)]
        for a, b in zip(jax.tree.leaves(saved[0]), jax.tree.leaves(saved[1])):
            assert np.asarray(a).tobytes() == np.asarray(b).tobytes(), name
