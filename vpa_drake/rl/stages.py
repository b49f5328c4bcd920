"""The stages that made each committed policy, as data (systems/training/stages.yaml), and how to replay them.

A stage is one training run resumed from the stage before it (`start`), with the recipe and code of one commit. Its
end state is in git: `git show COMMIT:models/policy/checkpoints/<kind>_latest.pt` is the checkpoint the stage ended
with (its own config inside, the record of what actually ran). `vpa train stages` lists them with the commands that
replay one: the code of the stage's commit, the checkpoint of the stage it starts from, its recipe to its last
iteration. Stages before the current code ran with observations or rewards that the code has since changed, so a
replay checks out the stage's commit rather than running old recipes on new code.
"""

from __future__ import annotations

import typing
from dataclasses import dataclass
from pathlib import Path

from vpa_drake.config import load_typed
from vpa_drake.errors import InputError

STAGES_FILE = "training/stages.yaml"  # under systems/
CHECKPOINT = "models/policy/checkpoints/{kind}_latest.pt"

Kind = typing.Literal["teacher", "student"]


@dataclass(frozen=True)
class Stage:
    """One training run of a committed policy's history.

    Attributes:
        name: Unique within the file.
        kind: "teacher" (PPO) or "student" (DAgger).
        recipe: The training YAML (under systems/training/ at `commit`) the stage ran.
        start: The stage whose end checkpoint it resumes ("" = fresh weights). A student stage resumes a student
            stage's weights (distill.student_init) and names its teacher in `teacher`.
        teacher: For a student stage, the teacher stage it was distilled from.
        first_iteration: Iteration counter at the stage's start (a student round counts from 0).
        last_iteration: Iteration counter at its end.
        samples: Samples at its end (the checkpoint's counter: a teacher's count across stages, a student's per round).
        commit: The commit holding its end checkpoint (and the code and recipe it ran with).
        about: What changed in this stage and why.
        start_commit: Where the start checkpoint is read, when a later commit converted it to this stage's code
            ("" = the start stage's own commit).
    """

    name: str
    kind: Kind
    recipe: str
    start: str
    first_iteration: int
    last_iteration: int
    samples: int
    commit: str
    about: str
    teacher: str = ""
    start_commit: str = ""


@dataclass(frozen=True)
class PolicyHistory:
    """The stages of one committed policy file, oldest first."""

    policy: str  # under models/, e.g. policy/teacher.onnx
    stages: tuple[Stage, ...]


@dataclass(frozen=True)
class Stages:
    """Every committed policy's history."""

    policies: tuple[PolicyHistory, ...]

    def stage(self, name: str) -> Stage:
        """The stage called `name`."""
        for history in self.policies:
            for stage in history.stages:
                if stage.name == name:
                    return stage
        raise InputError(f"no stage {name!r} (stages: {', '.join(self.names())})")

    def names(self) -> list[str]:
        """Every stage name, in file order."""
        return [s.name for h in self.policies for s in h.stages]


def load_stages(path: str | Path | None = None) -> Stages:
    """The stages file (default systems/training/stages.yaml), checked: unique names, every `start` and `teacher`
    an earlier stage of the right kind, iterations that continue where the start stage ended."""
    from vpa_drake.paths import systems_dir

    path = systems_dir() / STAGES_FILE if path is None else Path(path)
    stages = load_typed(Stages, path)
    seen: dict[str, Stage] = {}
    for history in stages.policies:
        for s in history.stages:
            if s.name in seen:
                raise InputError(f"{path}: stage {s.name!r} named twice")
            if s.start and (s.start not in seen or seen[s.start].kind != s.kind):
                raise InputError(f"{path}: stage {s.name!r} starts from {s.start!r}, not an earlier {s.kind} stage")
            if s.kind == "student" and (s.teacher not in seen or seen[s.teacher].kind != "teacher"):
                raise InputError(f"{path}: student stage {s.name!r} names no earlier teacher stage ({s.teacher!r})")
            if s.kind == "teacher" and s.start and s.first_iteration != seen[s.start].last_iteration:
                raise InputError(
                    f"{path}: stage {s.name!r} starts at iteration {s.first_iteration}, "
                    f"but {s.start!r} ended at {seen[s.start].last_iteration}"
                )
            if s.last_iteration < s.first_iteration:
                raise InputError(f"{path}: stage {s.name!r} ends before it starts")
            seen[s.name] = s
    return stages


def replay_commands(stages: Stages, name: str, workdir: str = "../replay") -> list[str]:
    """Shell commands that re-run stage `name` in a checkout of its commit: the start checkpoints go where the
    stage's recipe reads them (a teacher resumes runs/teacher/latest.pt; a student distils from that teacher and
    starts from models/policy/checkpoints/student_latest.pt, as every committed student recipe says)."""
    s = stages.stage(name)
    lines = [f"git worktree add {workdir} {s.commit}", f"cd {workdir} && pip install -e . && mkdir -p runs/teacher"]
    start = stages.stage(s.start) if s.start else None
    start_commit = s.start_commit or (start.commit if start else "")
    if s.kind == "teacher":
        if start:
            lines.append(f"git show {start_commit}:{CHECKPOINT.format(kind='teacher')} > runs/teacher/latest.pt")
        resume = " --resume" if start else ""
        lines.append(
            f"vpa train teacher --config systems/training/{s.recipe}{resume} --max-iterations {s.last_iteration}"
        )
        return lines
    teacher = stages.stage(s.teacher)
    lines.append(f"git show {teacher.commit}:{CHECKPOINT.format(kind='teacher')} > runs/teacher/latest.pt")
    student = CHECKPOINT.format(kind="student")
    if start:
        lines.append(f"git show {start_commit}:{student} > {student}")
    lines.append(f"vpa train student --config systems/training/{s.recipe} --max-iterations {s.last_iteration}")
    return lines
