"""Training recipes: a recipe that refines a `base` recipe, as the committed teacher recipes do."""

import pytest

from vpa_drake.errors import InputError
from vpa_drake.paths import systems_dir
from vpa_drake.rl.config import load_config


def test_a_recipe_refines_its_base_key_by_key(tmp_path):
    (tmp_path / "base.yaml").write_text("env:\n  num_envs: 64\n  reward_weights: {feet_slip: -3.0}\nseed: 4\n")
    (tmp_path / "stage.yaml").write_text("base: base.yaml\nenv:\n  reward_weights: {torque: -0.5}\n")
    cfg = load_config(tmp_path / "stage.yaml")
    assert (cfg.env.num_envs, cfg.seed) == (64, 4)
    assert (cfg.env.reward_weights.feet_slip, cfg.env.reward_weights.torque) == (-3.0, -0.5)


def test_a_typo_in_a_refining_recipe_names_the_key(tmp_path):
    (tmp_path / "base.yaml").write_text("seed: 1\n")
    (tmp_path / "stage.yaml").write_text("base: base.yaml\nenv:\n  reward_wieghts: {}\n")
    with pytest.raises(InputError, match="reward_wieghts"):
        load_config(tmp_path / "stage.yaml")


@pytest.mark.parametrize(
    ("text", "message"), [("base: stage.yaml\n", "cycle"), ("base: missing.yaml\n", "not found"), ("base: 3\n", "base")]
)
def test_a_broken_base_is_an_error_naming_it(tmp_path, text, message):
    (tmp_path / "stage.yaml").write_text(text)
    with pytest.raises(InputError, match=message):
        load_config(tmp_path / "stage.yaml")


def test_the_deployable_teacher_recipe_is_the_committed_one_on_the_eight_actions_alone():
    base, eight = (
        load_config(systems_dir() / "training/teacher.yaml"),
        load_config(systems_dir() / "training/teacher_eight.yaml"),
    )
    assert (eight.env.library, base.env.library) == ("", "out/library")
    assert eight.env.motions == base.env.motions and eight.ppo == base.ppo
    changed = {k for k, v in vars(eight.env.reward_weights).items() if v != getattr(base.env.reward_weights, k)}
    assert changed == {"keypoint_tracking", "feet_slip", "feet_landing"}  # the rest as the base recipe says
