"""`vpa train-lifter`'s recipe: the committed one holds the committed lifter's settings, typos and wrong types are
errors naming the key, the command line's flags replace the file's values."""

from __future__ import annotations

import ast
import dataclasses
from pathlib import Path

import pytest

from vpa_drake.cli import build_parser, main
from vpa_drake.errors import InputError
from vpa_drake.paths import models_dir, systems_dir
from vpa_drake.pose.eval_commands import lifter_overrides
from vpa_drake.pose.lifter_training import load_lifter_recipe
from vpa_drake.pose.lifting import read_checkpoint

COMMITTED = systems_dir() / "training" / "lifter.yaml"


@pytest.mark.parametrize(("recipe", "member"), [("lifter.yaml", 0), ("lifter_seed1.yaml", 1)])
def test_the_committed_recipes_are_the_committed_lifters_members(recipe, member):
    """Every setting member `member` of models/pose/lifter.pt records (as str) is the recipe's; its mocap folders
    were the defaults (the recipe's []). Settings added since (own_fraction, ...) are not recorded."""
    config = load_lifter_recipe(systems_dir() / "training" / recipe)
    recorded = read_checkpoint(models_dir() / "pose" / "lifter.pt")["meta"]["members"][member]
    ours = dataclasses.asdict(config)
    assert config.mocap_dirs == () and (recorded["seed"], recorded["steps"]) == (config.seed, config.steps)
    for key, text in recorded["config"].items():
        if key == "mocap_dirs":
            continue
        if isinstance(ours[key], dict):  # a section: the keys it had then
            then = ast.literal_eval(text)
            assert {k: ours[key][k] for k in then} == then, key
        else:
            assert str(ours[key]) == text, key


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ("noise: {sdt: 0.1}\n", "sdt"),  # a typo in a section
        ("stpes: 10\n", "stpes"),
        ("steps: many\n", "steps"),  # wrong types
        ("mix: {own_fraction: '0.2'}\n", "own_fraction"),
        ("out: 3\n", "out"),
        ("lifter: {filter_widths: 3}\n", "filter_widths"),
        ("batch_size: 0\n", "batch_size"),  # out of bounds
    ],
)
def test_a_bad_key_or_value_is_an_error_naming_it(tmp_path, capsys, monkeypatch, text, key):
    path = tmp_path / "mine.yaml"
    path.write_text(f"base: {COMMITTED}\n{text}")
    with pytest.raises(InputError, match=key) as err:
        load_lifter_recipe(path)
    assert str(path) in str(err.value)
    # The command (no flag that would replace the bad value): a one-line error naming it, nothing written.
    monkeypatch.chdir(tmp_path)
    assert main(["train-lifter", "--config", str(path)]) == 2
    assert key in capsys.readouterr().err and [p.name for p in tmp_path.iterdir()] == ["mine.yaml"]


def test_the_command_lines_flags_replace_the_recipes_values(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text(f"base: {COMMITTED}\nsteps: 7\nbatch_size: 16\nmix: {{own_fraction: 0.2}}\n")
    argv = ["train-lifter", "--config", str(path), "--steps", "3", "--own-fraction", "0.1", "--init", "a.pt"]
    args = build_parser().parse_args([*argv, "--own", "mine", "--hold-out", "jog*", "-o", "x.pt"])
    config = load_lifter_recipe(args.config, lifter_overrides(args))
    base = load_lifter_recipe()
    assert (config.steps, config.batch_size, config.learning_rate) == (3, 16, base.learning_rate)
    assert config.mix == dataclasses.replace(base.mix, own_fraction=0.1)  # a section merged key by key
    assert (config.init, config.own_dirs, config.held_out_clips) == (Path("a.pt"), (Path("mine"),), ("jog*",))
    assert (config.out, config.log_dir) == (Path("x.pt"), base.log_dir)
    # No flags: the recipe as it is.
    assert load_lifter_recipe(path, lifter_overrides(build_parser().parse_args(["train-lifter"]))).steps == 7
