"""`vpa batch` on a local Ray with 2 CPUs: three short inputs, one corrupt; isolation, summary, resume, loopback."""

import importlib.util
import ipaddress
import json
import re
import subprocess
import sys

import numpy as np
import pytest

# Not imported here: the local Ray binds to loopback only if vpa_drake.batch sets its switch before the first import.
pytestmark = pytest.mark.skipif(
    importlib.util.find_spec("ray") is None, reason="Ray is the optional batch extra: pip install -e .[batch]"
)

from pose.test_bvh import tiny_bvh_text  # noqa: E402 - after the skip mark (Ray is optional)
from sim.test_policy_system import ZeroPolicy, write_policy  # noqa: E402 - after the skip mark (Ray is optional)

from vpa_drake.actions import make_action  # noqa: E402 - after the skip mark (Ray is optional)
from vpa_drake.batch import BatchOptions, run_batch  # noqa: E402 - after the skip mark (Ray is optional)

RAY_PROCESSES = re.compile(r'"(gcs_server|raylet|ray::[^"]*)"')


def ray_listening_addresses() -> list[str]:
    """Local addresses of the TCP sockets Ray's processes listen on (ss -ltnp)."""
    out = subprocess.run(["ss", "-ltnpH"], capture_output=True, text=True, check=True).stdout
    return [
        line.split()[3].rsplit(":", 1)[0].strip("[]").removeprefix("::ffff:")
        for line in out.splitlines()
        if RAY_PROCESSES.search(line)
    ]


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("inputs")
    human = make_action("flagger_signaling", seed=1, real=False)
    human.frames(0, int(1.4 * human.fps)).save(folder / "flagger.npz")
    frames = np.zeros((40, 6 + 3 * 20))
    frames[:, 1] = 97.0  # standing still for 1.3 s at 30 fps
    (folder / "stand.bvh").write_text(tiny_bvh_text(frames))
    (folder / "broken.bvh").write_text("HIERARCHY\nROOT Hip\n{ OFFSET 0 0\n")
    (folder / "notes.md").write_text("not an input")
    return folder


def test_batch_isolates_the_bad_file_resumes_and_listens_on_loopback(inputs, tmp_path):
    policy = write_policy(tmp_path / "zero.onnx", module=ZeroPolicy())
    options = BatchOptions(policy=str(policy))
    out = tmp_path / "out"
    seen = []

    def on_row(row) -> None:
        seen.append(ray_listening_addresses())

    rows = {r.file: r for r in run_batch(inputs, out, options=options, num_cpus=2, on_row=on_row)}
    assert sorted(rows) == ["broken.bvh", "flagger.npz", "stand.bvh"]
    broken = rows["broken.bvh"]
    assert broken.status == "error" and broken.verdict is None and "\n" not in broken.failure
    for name in ("flagger.npz", "stand.bvh"):
        r = rows[name]
        assert r.status == "done" and r.verdict in ("pass", "fail") and r.mpjpe_mm > 0 and r.wall_s > 0, r
        assert (out / name / "report.json").is_file() and (out / name / "log.txt").stat().st_size > 0
    addresses = [a for snapshot in seen for a in snapshot]
    assert addresses and all(ipaddress.ip_address(a).is_loopback for a in addresses), addresses

    summary = json.loads((out / "summary.json").read_text())
    assert summary["counts"] == {
        "files": 3,
        "passed": sum(r.verdict == "pass" for r in rows.values()),
        "failed": sum(r.verdict == "fail" for r in rows.values()),
        "errors": 1,
        "skipped": 0,
    }
    table = (out / "summary.md").read_text()
    assert "| broken.bvh | error |" in table and table.count("\n| ") == 1 + 3  # header + a row per file

    # A rerun reuses the finished files and tries the failed one again.
    again = {r.file: r for r in run_batch(inputs, out, options=options, num_cpus=2)}
    assert again["flagger.npz"].skipped and again["stand.bvh"].skipped and not again["broken.bvh"].skipped
    assert again["flagger.npz"].mpjpe_mm == rows["flagger.npz"].mpjpe_mm
    assert json.loads((out / "summary.json").read_text())["counts"]["skipped"] == 2


def test_vpa_help_and_other_commands_do_not_import_ray():
    code = (
        "import sys; from vpa_drake.cli import build_parser; build_parser().parse_args(['batch', 'in', "
        "'--output', 'o']); print('ray' in sys.modules)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "False"


@pytest.mark.parametrize(
    "args, mentions",
    [
        (["{tmp}/none", "--output", "{tmp}/o"], "input folder not found"),
        (["{inputs}", "--simulators", "gazebo", "--output", "{tmp}/o"], "--simulators"),
        (["{inputs}", "--policy", "{tmp}/none.onnx", "--output", "{tmp}/o"], "none.onnx"),
        (["{inputs}", "--num-cpus", "0", "--output", "{tmp}/o"], "--num-cpus"),
        (["{inputs}", "--output", "{inputs}/notes.md"], "not a folder"),
    ],
)
def test_bad_batch_options_are_one_line_before_any_task(inputs, tmp_path, capsys, args, mentions):
    from test_hostile import assert_bad_input

    from vpa_drake.cli import main

    rc = main(["batch", *(a.format(tmp=tmp_path, inputs=inputs) for a in args)])
    assert_bad_input(rc, capsys.readouterr().err, mentions)
    assert not (tmp_path / "o").exists()
