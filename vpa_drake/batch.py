"""`vpa batch`: the `vpa run` pipeline on every input file of a folder, one Ray task per file.

A local Ray (listening on 127.0.0.1 only) by default; `address` names a running Ray cluster to spread the files
over its nodes (each node needs vpa-drake installed, and the input and output folders on a filesystem every node
sees). Ray is the optional extra `batch` (`pip install -e .[batch]`), imported inside `run_batch` only.

Each file's task fills a staging folder (its `vpa run` outputs, log.txt and its row, row.json) that replaces
OUTPUT/<file name>/ in one rename when the task ends, so an interrupted task leaves the earlier folder as it was.
One bad file is one failed row: its error is caught in its task (the row says why, log.txt has the traceback), or
its task's crash is caught in the driver, and the other files go on. A file whose folder holds a "done" row for the
same input bytes and options is skipped, so a rerun resumes; failed files are tried again. After each file the
summary table (per file: verdict, failure, MPJPE, wall time) is rewritten as OUTPUT/summary.md and
OUTPUT/summary.json, atomically.
"""

from __future__ import annotations

import hashlib
import ipaddress
import json
import os
import time
import traceback
from dataclasses import asdict, dataclass, field
from pathlib import Path

from vpa_drake.errors import InputError
from vpa_drake.fileio import staged_dir, write_json_atomic, write_text_atomic

ROW_FILE = "row.json"
LOCAL_ONLY_ENV = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"  # "0": Ray binds its servers to the loopback address


@dataclass(frozen=True)
class BatchOptions:
    """What `vpa run` is asked to do with every file (a row is reused only if these are unchanged)."""

    policy: str | None = None  # None: the committed student
    simulators: str = "drake"  # comma-separated, as `vpa run --simulators`
    retargeter: str = "network"
    gate: str | None = None  # None: systems/verify.yaml


@dataclass
class Row:
    """One file's line of the summary."""

    file: str
    status: str  # "done" (a verification report) or "error" (the run raised or its task crashed)
    verdict: str | None = None  # "pass" when every action the file holds passes in Drake, else "fail"
    failure: str | None = None  # the failed checks per action, or the error
    mpjpe_mm: float | None = None  # Drake MPJPE, mean over the file's actions
    actions: dict = field(default_factory=dict)  # per action: verdict, failures, Drake MPJPE
    wall_s: float = 0.0
    skipped: bool = False  # reused from an earlier run
    input_sha256: str = ""
    options: dict = field(default_factory=dict)


def input_files(input_dir: Path) -> list[Path]:
    """The files of `input_dir` that `vpa run` reads (by extension), sorted by name."""
    from vpa_drake.pose.readers import READERS

    if not input_dir.is_dir():
        raise InputError(f"input folder not found: {input_dir}")
    files = sorted(p for p in input_dir.iterdir() if p.is_file() and p.suffix.lower() in READERS)
    if not files:
        raise InputError(f"{input_dir}: no input files ({', '.join(sorted(READERS))})")
    return files


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _one_line(err: BaseException) -> str:
    text = str(err).strip().splitlines()
    return f"{type(err).__name__}: {text[0] if text else ''}"


def run_file(input_path: str, output_dir: str, options: dict) -> dict:
    """`vpa run` on one file into `output_dir` (the body of a Ray task); its Row as a dict, failures included."""
    from rich.console import Console

    from vpa_drake.gate import load_gate
    from vpa_drake.pipeline import run_pipeline

    path = Path(input_path)
    row = Row(file=path.name, status="error", input_sha256=_sha256(path), options=options)
    start = time.perf_counter()
    with staged_dir(output_dir) as out, open(out / "log.txt", "w") as log:
        try:
            report = run_pipeline(
                path,
                out,
                policy=options["policy"],
                simulators=tuple(options["simulators"]),
                retargeter=options["retargeter"],
                gate=load_gate(options["gate"]),
                console=Console(file=log, width=120),
            )
            actions = {
                name: {"verdict": r["verdict"], "failures": r["failures"], "mpjpe_mm": r["drake"]["mpjpe_mm"]}
                for name, r in report["actions"].items()
            }
            failed = [
                f"{name}: {', '.join(a['failures']) or 'fails'}"
                for name, a in actions.items()
                if a["verdict"] != "pass"
            ]
            row.status, row.actions = "done", actions
            row.verdict = "fail" if failed else "pass"
            row.failure = "; ".join(failed) or None
            row.mpjpe_mm = sum(a["mpjpe_mm"] for a in actions.values()) / len(actions)
        except Exception as err:  # noqa: BLE001 - one bad file is one failed row, whatever it raised
            row.failure = _one_line(err)
            log.write(traceback.format_exc())
        row.wall_s = time.perf_counter() - start
        write_json_atomic(out / ROW_FILE, asdict(row))
    return asdict(row)


def _done_row(path: Path, out: Path, options: dict) -> Row | None:
    """The saved row of an earlier run on the same bytes with the same options, if any."""
    saved = out / ROW_FILE
    if not saved.is_file():
        return None
    try:
        data = json.loads(saved.read_text())
        row = Row(**data)
    except (ValueError, TypeError):
        return None  # an unreadable row: run the file again
    if row.status != "done" or row.options != options or row.input_sha256 != _sha256(path):
        return None
    row.skipped = True
    return row


def summary_markdown(rows: list[Row], title: str) -> str:
    """The summary table as markdown."""

    def cell(value) -> str:
        return "–" if value is None else str(value).replace("|", "/").replace("\n", " ")

    counts = _counts(rows)
    lines = [
        f"# vpa batch: {title}",
        "",
        f"{counts['files']} files: {counts['passed']} pass, {counts['failed']} fail, {counts['errors']} errors "
        f"({counts['skipped']} reused from an earlier run).",
        "",
        "| file | verdict | failure | MPJPE mm | wall s |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        verdict = r.verdict or "error"
        mpjpe = None if r.mpjpe_mm is None else f"{r.mpjpe_mm:.1f}"
        wall = f"{r.wall_s:.1f}" + (" (earlier run)" if r.skipped else "")
        lines.append(f"| {cell(r.file)} | {verdict} | {cell(r.failure)} | {cell(mpjpe)} | {wall} |")
    return "\n".join(lines) + "\n"


def _counts(rows: list[Row]) -> dict:
    return {
        "files": len(rows),
        "passed": sum(r.verdict == "pass" for r in rows),
        "failed": sum(r.verdict == "fail" for r in rows),
        "errors": sum(r.status == "error" for r in rows),
        "skipped": sum(r.skipped for r in rows),
    }


def _write_summary(output: Path, title: str, rows: dict[str, Row | None]) -> None:
    finished = [r for r in rows.values() if r is not None]
    write_json_atomic(
        output / "summary.json",
        {
            "input": title,
            "counts": _counts(finished),
            "pending": [name for name, r in rows.items() if r is None],
            "files": [asdict(r) for r in finished],
        },
    )
    write_text_atomic(output / "summary.md", summary_markdown(finished, title))


def _checked_options(options: BatchOptions, input_dir: Path, output: Path) -> dict:
    """The options as every task gets them (absolute paths, simulators as a list), after every check that needs no
    work: the policy loads and fits the robot, the simulators are known, the gate loads, the output folder is new,
    empty or an earlier batch's. A bad option fails here, before any task."""
    from vpa_drake.gate import load_gate
    from vpa_drake.pipeline import resolve_policy
    from vpa_drake.rl.export import load_policy
    from vpa_drake.sim.verify import SIMULATORS
    from vpa_drake.validation import check_output_dir, parse_simulators

    simulators = parse_simulators(options.simulators, SIMULATORS, required="drake")
    policy = resolve_policy(options.policy)
    load_policy(policy)
    load_gate(options.gate)
    check_output_dir(output, inputs=(input_dir, policy, policy.with_suffix(".json"), options.gate))
    return {
        "policy": str(policy.resolve()),
        "simulators": list(simulators),
        "retargeter": options.retargeter,
        "gate": None if options.gate is None else str(Path(options.gate).resolve()),
    }


def run_batch(
    input_dir: str | Path,
    output: str | Path,
    *,
    options: BatchOptions = BatchOptions(),
    address: str | None = None,
    num_cpus: int | None = None,
    cpus_per_file: float = 1.0,
    on_row=None,
) -> list[Row]:
    """Run every input file of `input_dir` as a Ray task; the rows in file order (see the module docstring).

    `address`: a Ray cluster ("auto", "HOST:PORT", "ray://HOST:PORT"); None starts a local Ray on 127.0.0.1 with
    `num_cpus` CPUs (default: all). `on_row(row)` is called as each file finishes (e.g. to print progress).
    """
    input_dir, output = Path(input_dir), Path(output)
    files = input_files(input_dir)
    opts = _checked_options(options, input_dir, output)
    rows: dict[str, Row | None] = {}
    todo: list[Path] = []
    for path in files:
        rows[path.name] = _done_row(path, output / path.name, opts)
        if rows[path.name] is None:
            todo.append(path)
    output.mkdir(parents=True, exist_ok=True)
    _write_summary(output, str(input_dir), rows)
    for row in rows.values():
        if row is not None and on_row is not None:
            on_row(row)
    if todo:
        _run_tasks(todo, output, opts, rows, str(input_dir), address, num_cpus, cpus_per_file, on_row)
    return [rows[p.name] for p in files]


def _run_tasks(
    todo: list[Path],
    output: Path,
    opts: dict,
    rows: dict,
    title: str,
    address: str | None,
    num_cpus: int | None,
    cpus_per_file: float,
    on_row,
) -> None:
    if address is None:
        # A private local Ray, every server on 127.0.0.1: Ray's single-machine mode (its default on macOS and
        # Windows) takes the loopback address as the node's, and binds to it. Read when ray is first imported.
        os.environ[LOCAL_ONLY_ENV] = "0"
    try:
        import ray
    except ImportError as err:
        raise InputError(f"vpa batch needs Ray ({err}): pip install -e .[batch]") from None

    if address is None:
        ray.init(
            address="local", num_cpus=num_cpus, include_dashboard=False, log_to_driver=False, configure_logging=False
        )
    else:
        ray.init(address=address, log_to_driver=False, configure_logging=False)
    try:
        if address is None and not ipaddress.ip_address(ray.util.get_node_ip_address()).is_loopback:
            raise RuntimeError(
                f"the local Ray took {ray.util.get_node_ip_address()} (not loopback): ray was "
                f"imported before {LOCAL_ONLY_ENV}=0 was set; run vpa batch in a new process"
            )
        task = ray.remote(num_cpus=cpus_per_file, max_retries=0)(run_file)
        pending = {task.remote(str(p.resolve()), str((output / p.name).resolve()), opts): p for p in todo}
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            path = pending.pop(ready[0])
            try:
                row = Row(**ray.get(ready[0]))
            except Exception as err:  # noqa: BLE001 - the task's worker died (a crash in native code)
                row = Row(file=path.name, status="error", failure=_one_line(err), options=opts)
            rows[path.name] = row
            _write_summary(output, title, rows)
            if on_row is not None:
                on_row(row)
    finally:
        ray.shutdown()
