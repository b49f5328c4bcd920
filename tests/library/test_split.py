"""The committed split: held-out sources are refused by training, whatever file they arrive in."""

from pathlib import Path

import pytest

from vpa_drake.errors import InputError
from vpa_drake.library.sources import shared_group
from vpa_drake.library.split import HELDOUT, TRAIN, Split, load_split, refuse_heldout
from vpa_drake.paths import systems_dir
from vpa_drake.rl.clips import resolve_clip_paths
from vpa_drake.rl.config import load_config


def test_a_peer_retargeting_shares_the_split_of_the_recording_it_was_made_from():
    split = load_split()
    assert shared_group("../data/mocap/omomo/sub3_largebox_003_g1_reference.npz") == "omomo_sub3"
    assert split.of(shared_group("sub3_largebox_003_g1_reference.npz")) == HELDOUT
    assert split.of(shared_group("131_02.bvh")) == HELDOUT and split.of(shared_group("MAC_Walk1.c3d")) == TRAIN


def test_training_on_a_held_out_file_is_refused_naming_it():
    paths = [Path("models/motions/eight/pipe_carry.npz"), Path("x/sub3_largebox_003_g1_reference.npz")]
    with pytest.raises(InputError, match=r"sub3_largebox_003_g1_reference\.npz \(omomo_sub3\)"):
        refuse_heldout(paths, "env.motions")
    refuse_heldout(paths, "env.motions", Split(heldout_groups=("cmu_131",)))  # another split: allowed


POLICY_RECIPES = sorted(
    p.name for p in (systems_dir() / "training").glob("*.yaml") if p.name.startswith(("teacher", "student"))
)


@pytest.mark.parametrize("recipe", POLICY_RECIPES)
def test_no_committed_policy_recipe_trains_on_a_held_out_file(recipe):
    refuse_heldout(resolve_clip_paths(load_config(systems_dir() / "training" / recipe).env.motions), recipe)


def test_the_training_env_refuses_a_held_out_motion_before_loading_it(tmp_path):
    from vpa_drake.rl.clips import load_training_clips
    from vpa_drake.rl.config import EnvConfig

    (tmp_path / "sub3_largebox_003_g1_reference.npz").write_bytes(b"not read")
    with pytest.raises(InputError, match=r"env\.motions: held out .*omomo_sub3"):
        load_training_clips(EnvConfig(motions=[str(tmp_path / "*.npz")]))
