"""`vpa train-retargeter`'s recipe: the committed one holds the committed network's settings, typos and wrong types
are errors naming the key, the command line's flags replace the file's values."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

from vpa_drake.cli import build_parser, main
from vpa_drake.errors import InputError
from vpa_drake.paths import models_dir, systems_dir
from vpa_drake.retarget.commands import _recipe_overrides
from vpa_drake.retarget.dataset import clip_loaders
from vpa_drake.retarget.train import load_retargeter_recipe
from vpa_drake.robots import G1
from vpa_drake.validation import load_torch

COMMITTED = systems_dir() / "training" / "retargeter.yaml"


def test_the_committed_recipe_is_the_committed_networks():
    """The training config retarget_net.json records, the checkpoint's seed and steps, no CV or ablation runs, and
    the generated clips it trained and was tested on (the suite's and its sampled trials'), all the recipe's."""
    recipe = load_retargeter_recipe()
    weights = models_dir() / G1.retarget_weights
    recorded = json.loads(weights.with_suffix(".json").read_text())
    checkpoint = load_torch(weights, "retargeting network")
    assert json.loads(json.dumps(dataclasses.asdict(recipe.train))) == recorded["config"]
    assert (checkpoint["seed"], checkpoint["steps"]) == (recipe.train.seed, recipe.train.steps)
    assert (recipe.robot, recipe.output, recipe.cv_steps, recipe.ablation_steps) == ("g1", None, 0, 0)
    assert "cross_validation" not in recorded
    generated = clip_loaders(
        mocap=None,
        suite=recipe.suite,
        trial_subjects=recipe.trial_subjects,
        seed=recipe.train.seed,
        use_mocap=False,
    )
    clips = [*checkpoint["split_train"], *checkpoint["split_test"]]
    assert sorted(generated) == sorted(c for c in clips if c.split("/")[0] in ("eight", "trials"))


def test_the_h1_recipe_is_the_g1_recipe_for_the_h1_with_unsaturated_outputs():
    """retargeter_h1.yaml refines the G1's: the robot and the saturation penalty differ, nothing else."""
    g1 = load_retargeter_recipe()
    h1 = load_retargeter_recipe(COMMITTED.with_name("retargeter_h1.yaml"))
    assert (h1.robot, h1.train.net.saturation_weight, g1.train.net.saturation_weight) == ("h1", 1.0, 0.0)
    net = dataclasses.replace(h1.train.net, saturation_weight=0.0)
    assert dataclasses.replace(h1, robot="g1", train=dataclasses.replace(h1.train, net=net)) == g1


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ("train: {net: {hiden: 32}}\n", "hiden"),  # typos
        ("sute: eight\n", "sute"),
        ("train: {lr: fast}\n", "lr"),  # wrong types and values
        ("motions: 5\n", "motions"),
        ("trial_subjects: 2.5\n", "trial_subjects"),
        ("train: {net: {limb_stage: {limbs: leg}}}\n", "limbs"),
        ("robot: g2\n", "robot"),
        ("train: {batch: 0}\n", "batch"),
    ],
)
def test_a_bad_key_or_value_is_an_error_naming_it(tmp_path, capsys, monkeypatch, text, key):
    path = tmp_path / "mine.yaml"
    path.write_text(f"base: {COMMITTED}\n{text}")
    with pytest.raises(InputError, match=key) as err:
        load_retargeter_recipe(path)
    assert str(path) in str(err.value)
    # The command (no flag that would replace the bad value): a one-line error naming it, nothing written.
    monkeypatch.chdir(tmp_path)
    assert main(["train-retargeter", "--config", str(path)]) == 2
    assert key in capsys.readouterr().err and [p.name for p in tmp_path.iterdir()] == ["mine.yaml"]


def test_the_command_lines_flags_replace_the_recipes_values(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text(f"base: {COMMITTED}\ntrain: {{lr: 1.0e-3, seed: 4}}\ncv_steps: 10\n")
    argv = ["train-retargeter", "--config", str(path), "--steps", "5", "--robot", "h1", "--suite", "", "--motions", "m"]
    recipe = load_retargeter_recipe(path, _recipe_overrides(build_parser().parse_args(argv)))
    base = load_retargeter_recipe()
    assert (recipe.train.steps, recipe.train.lr, recipe.train.seed) == (5, 1e-3, 4)  # train merged key by key
    assert (recipe.robot, recipe.suite, recipe.motions, recipe.cv_steps) == ("h1", "", Path("m"), 10)
    assert (recipe.train.net, recipe.trial_subjects) == (base.train.net, base.trial_subjects)
    flags = build_parser().parse_args([*argv, "--seed", "2", "--cv-steps", "0"])
    seeded = load_retargeter_recipe(path, _recipe_overrides(flags))
    assert (seeded.train.seed, seeded.cv_steps) == (2, 0)  # 0 given is 0, not "not given"
