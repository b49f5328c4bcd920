"""Teacher PPO and student DAgger distillation with rsl_rl's algorithms, in our own loop.

The loop adds what a long CPU run needs: a progress bar, TensorBoard scalars, a progress.jsonl line per
iteration (samples, wall time, survival, tracking errors), and a checkpoint (`latest.pt`, overwritten) every
few minutes and on SIGINT/SIGTERM holding algorithm, optimizer, env and RNG state, so `--resume` continues
bit-for-bit. Each checkpoint also exports the policy (`<kind>_policy.onnx` + JSON) beside it.

The policy acts and learns on `cfg.device` (the env's math stays on the CPU; observations move to the device).
Under torchrun several processes train together (vpa_drake/rl/distributed.py): samples and logged metrics count
all ranks, and only rank 0 writes files.
"""

from __future__ import annotations

import json
import signal
import time
from collections.abc import Callable
from pathlib import Path

import torch
from rsl_rl.algorithms import PPO, Distillation
from rsl_rl.models import MLPModel
from tqdm import tqdm

from vpa_drake.errors import InputError
from vpa_drake.fileio import atomic_path
from vpa_drake.rl import distributed
from vpa_drake.rl import obs as O
from vpa_drake.rl.clips import load_training_clips
from vpa_drake.rl.config import EnvConfig, TrainConfig, from_dict, to_dict
from vpa_drake.rl.distributed import Ranks
from vpa_drake.rl.env import TrackingEnv
from vpa_drake.rl.export import export_policy, metadata
from vpa_drake.rl.models import Student, TeacherActor
from vpa_drake.validation import load_torch

CRITIC_GROUPS = ["privileged", "proprioception", "targets"]


def _actor_cfg(cfg: TrainConfig) -> dict:
    return {
        "class_name": TeacherActor,
        "latent_dim": cfg.model.latent_dim,
        "hidden_dims": [256, 256, 256],
        "activation": "elu",
        "obs_normalization": True,
        "distribution_cfg": {
            "class_name": "GaussianDistribution",
            "init_std": cfg.ppo.init_noise_std,
            "std_type": "scalar",
        },
    }


def rsl_config(cfg: TrainConfig, kind: str, ranks: Ranks = Ranks()) -> dict:
    """The rsl_rl train_cfg dict of a teacher (PPO) or student (Distillation) run (`ranks`: its multi-GPU part)."""
    p, d = cfg.ppo, cfg.distill
    if kind == "teacher":
        return {
            "algorithm": {
                "class_name": "PPO",
                "num_learning_epochs": p.num_learning_epochs,
                "num_mini_batches": p.num_mini_batches,
                "clip_param": p.clip_param,
                "gamma": p.gamma,
                "lam": p.lam,
                "learning_rate": p.learning_rate,
                "schedule": p.schedule,
                "desired_kl": p.desired_kl,
                "entropy_coef": p.entropy_coef,
                "value_loss_coef": p.value_loss_coef,
                "max_grad_norm": p.max_grad_norm,
                "normalize_advantage_per_mini_batch": False,
            },
            "actor": _actor_cfg(cfg),
            "critic": {
                "class_name": MLPModel,
                "hidden_dims": [256, 256, 256],
                "activation": "elu",
                "obs_normalization": True,
            },
            "obs_groups": {"actor": list(O.TEACHER_GROUPS), "critic": CRITIC_GROUPS},
            "num_steps_per_env": p.num_steps_per_env,
            "multi_gpu": ranks.multi_gpu_cfg(),
        }
    if kind == "student":
        return {
            "algorithm": {
                "class_name": "Distillation",
                "num_learning_epochs": d.num_learning_epochs,
                "gradient_length": d.gradient_length,
                "learning_rate": d.learning_rate,
                "max_grad_norm": d.max_grad_norm,
                "loss_type": "mse",
            },
            "student": {
                "class_name": Student,
                "latent_dim": cfg.model.latent_dim,
                "hidden_dims": [256, 256, 256],
                "activation": "elu",
                "obs_normalization": True,
            },
            "teacher": _actor_cfg(cfg),
            "obs_groups": {"student": list(O.STUDENT_GROUPS), "teacher": list(O.TEACHER_GROUPS)},
            "num_steps_per_env": d.num_steps_per_env,
            "multi_gpu": ranks.multi_gpu_cfg(),
        }
    raise InputError(f"unknown training kind {kind!r} (teacher or student)")


class _Stop:
    """Set by SIGINT/SIGTERM (to the signal's number) so the loop checkpoints and exits cleanly."""

    def __init__(self) -> None:
        self.signum: int | None = None

    def __call__(self, signum, frame) -> None:
        self.signum = signum

    @property
    def requested(self) -> bool:
        """A signal asked the loop to stop."""
        return self.signum is not None


def load_checkpoint(path: str | Path) -> dict:
    """A training checkpoint (plain tensors and types only)."""
    return load_torch(path, "training checkpoint")


def build(cfg: TrainConfig, kind: str, ranks: Ranks = Ranks()) -> tuple[TrackingEnv, PPO | Distillation]:
    """The env and the algorithm of this rank (the student's teacher from cfg.distill.teacher_checkpoint, its start
    from cfg.distill.student_init when set)."""
    torch.manual_seed(ranks.seed(cfg.seed))
    rcfg = rsl_config(cfg, kind, ranks)
    groups = dict.fromkeys(g for model_groups in rcfg["obs_groups"].values() for g in model_groups)
    motions, clip_groups = load_training_clips(cfg.env)
    env = TrackingEnv(cfg.env, motions, seed=ranks.seed(cfg.seed), groups=tuple(groups), clip_groups=clip_groups)
    alg_class = PPO if kind == "teacher" else Distillation
    alg = alg_class.construct_algorithm(env.get_observations(), env, rcfg, ranks.device(cfg.device))
    if kind == "student":
        teacher = load_checkpoint(Path(cfg.distill.teacher_checkpoint))
        alg.load(teacher["alg"], {"teacher": True}, strict=True)
        if cfg.distill.student_init:
            alg.load(load_checkpoint(Path(cfg.distill.student_init))["alg"], {"student": True}, strict=True)
    return env, alg


def _save(path: Path, kind: str, cfg: TrainConfig, env: TrackingEnv, alg, progress: dict, ranks: Ranks) -> None:
    """Rank 0 writes the checkpoint (every rank's env and RNG state) and exports the policy; all ranks call it."""
    states = distributed.gather_to_main({"env": env.state_dict(), "torch_rng": torch.get_rng_state()}, ranks)
    if not ranks.is_main:
        return
    state = {"kind": kind, "alg": alg.save(), **states[0], "config": json.dumps(to_dict(cfg)), **progress}
    if ranks.distributed:
        state["rank_states"] = states[1:]  # ranks 1..world_size-1
    with atomic_path(path) as tmp:
        torch.save(state, tmp)
    policy = alg.get_policy()
    groups = O.TEACHER_GROUPS if kind == "teacher" else O.STUDENT_GROUPS
    meta = metadata(
        kind,
        groups,
        cfg.env.action_scale,
        {
            "iteration": progress["iteration"],
            "samples": progress["samples"],
            "wall_s": round(progress["wall_s"], 1),
            "motions": cfg.env.motions,
            "env": to_dict(cfg.env),
        },
    )  # the env and reward config it trained with (analysis reads it)
    export_policy(policy.export_module(), meta, path.parent / f"{kind}_policy.onnx")


def _read_resume(path: Path, kind: str, ranks: Ranks) -> dict:
    """Rank 0 reads the checkpoint and hands it to every rank (the run folder need not be shared between nodes)."""
    ckpt, error = None, None
    if ranks.is_main:
        try:
            if not path.is_file():
                raise InputError(f"--resume: no checkpoint at {path}")
            ckpt = load_checkpoint(path)
            if ckpt["kind"] != kind:
                raise InputError(f"{path} is a {ckpt['kind']} checkpoint, not {kind}")
        except InputError as err:
            error = str(err)
    if ranks.distributed:
        box = [(ckpt, error)]
        torch.distributed.broadcast_object_list(box, src=0)
        ckpt, error = box[0]
    if error:
        raise InputError(error)
    return ckpt


def _resume(ckpt: dict, kind: str, cfg: TrainConfig, env: TrackingEnv, alg, ranks: Ranks) -> dict:
    """Load algorithm, env and RNG state of this rank from `ckpt`; its progress record."""
    alg.load(
        ckpt["alg"], None if kind == "teacher" else {"student": True, "teacher": True, "optimizer": True}, strict=True
    )
    # The optimiser's state came with the checkpoint, its learning rate too: a fixed rate is the recipe's (a resumed
    # fine-tune at a smaller rate must train at it); an adaptive one continues where it was.
    rate = cfg.ppo.learning_rate if kind == "teacher" else cfg.distill.learning_rate
    if kind == "student" or cfg.ppo.schedule == "fixed":
        for group in alg.optimizer.param_groups:
            group["lr"] = rate
        alg.learning_rate = rate
    others = ckpt.get("rank_states", [])  # ranks 1.. of the run that wrote it
    own = ckpt if ranks.is_main else others[ranks.rank - 1] if ranks.rank <= len(others) else None
    if own is not None:  # None: a rank the saved run did not have starts afresh from its seed
        if "env" in own and _same_env(json.loads(ckpt["config"])["env"], cfg.env) and env.same_clips(own["env"]):
            env.load_state_dict(own["env"])  # same clips and env: continue bit-for-bit
        torch.set_rng_state(own["torch_rng"])
    return {k: ckpt[k] for k in ("iteration", "samples", "wall_s")}


def train(
    cfg: TrainConfig,
    kind: str,
    resume: bool = False,
    show_progress: bool = True,
    stop_after_s: float | None = None,
    on_iteration: Callable[[dict], None] | None = None,
) -> dict:
    """Train until cfg.max_iterations (total, across resumes), or for `stop_after_s` seconds of wall time, or until
    SIGINT/SIGTERM; checkpoint; return the progress record (iteration, samples, wall_s) and `interrupted` (the number
    of the signal that stopped it, or None). `stop_after_s` counts from the call, building the env included, and
    lets one iteration run however short it is (a timed call always trains);
    `on_iteration(record)` sees each iteration's progress.jsonl record (e.g. for a caller's progress bar).
    Under torchrun every rank runs this; rank 0 writes the files and calls `on_iteration`."""
    ranks = distributed.init(cfg.device)
    try:
        return _train(cfg, kind, resume, show_progress, stop_after_s, on_iteration, ranks)
    finally:
        distributed.shutdown(ranks)


def _train(
    cfg: TrainConfig,
    kind: str,
    resume: bool,
    show_progress: bool,
    stop_after_s: float | None,
    on_iteration: Callable[[dict], None] | None,
    ranks: Ranks,
) -> dict:
    started = time.monotonic()  # the time limit counts building and resuming too
    run_dir = Path(cfg.run_dir)
    ckpt_path = run_dir / "latest.pt"
    env, alg = build(cfg, kind, ranks)
    device = alg.device
    progress = {"iteration": 0, "samples": 0, "wall_s": 0.0}
    if resume:
        progress = _resume(_read_resume(ckpt_path, kind, ranks), kind, cfg, env, alg, ranks)
    if ranks.distributed:
        alg.broadcast_parameters()  # every rank starts from rank 0's weights
    main = ranks.is_main
    writer = None
    if main:
        run_dir.mkdir(parents=True, exist_ok=True)
        _trim_log(run_dir / "progress.jsonl", progress["iteration"])
        from torch.utils.tensorboard import SummaryWriter

        writer = SummaryWriter(str(run_dir / "tb"), purge_step=progress["iteration"])
    stop = _Stop()
    old = {s: signal.signal(s, stop) for s in (signal.SIGINT, signal.SIGTERM)}
    steps = alg.storage.num_transitions_per_env
    batch = steps * env.num_envs * ranks.world_size  # samples per iteration, all ranks
    obs = env.get_observations()
    ep_return, ep_len = torch.zeros(env.num_envs), torch.zeros(env.num_envs)
    last_save = time.monotonic()
    bar = tqdm(
        total=cfg.max_iterations,
        initial=progress["iteration"],
        disable=not (show_progress and main),
        desc=f"train {kind}",
        unit="it",
        dynamic_ncols=True,
    )
    try:
        alg.train_mode()
        first = progress["iteration"]
        while progress["iteration"] < cfg.max_iterations:
            # Every rank stops together (a signal may reach one rank only); a timed call always trains once.
            out_of_time = (
                stop_after_s is not None
                and progress["iteration"] != first
                and time.monotonic() - started >= stop_after_s
            )
            if distributed.any_rank([stop.requested or out_of_time], ranks)[0]:
                break
            t0 = time.monotonic()
            finished_len, finished_ret, failed, logs = [], [], 0, {}
            with torch.inference_mode():
                for _ in range(steps):
                    actions = alg.act(obs.to(device))
                    obs, rewards, dones, extras = env.step(actions.cpu())
                    alg.process_env_step(obs.to(device), rewards.to(device), dones.to(device), extras)
                    ep_return += rewards
                    ep_len += 1
                    done_ids = torch.nonzero(dones).flatten()
                    finished_len += ep_len[done_ids].tolist()
                    finished_ret += ep_return[done_ids].tolist()
                    failed += int((dones & ~extras["time_outs"]).sum())
                    ep_return[done_ids], ep_len[done_ids] = 0.0, 0.0
                    for k, v in extras["log"].items():
                        logs[k] = logs.get(k, 0.0) + v / steps
                alg.compute_returns(obs.to(device))
            t1 = time.monotonic()
            losses = distributed.update(alg, ranks)
            t2 = time.monotonic()
            # Metrics over all ranks: episode sums and counts, failures, and the per-rank means of the env's logs.
            totals = distributed.sum_over_ranks(
                [sum(finished_len), sum(finished_ret), len(finished_len), failed, *logs.values()], ranks
            )
            len_sum, ret_sum, episodes, failed = totals[:4]
            logs = {k: v / ranks.world_size for k, v in zip(logs, totals[4:], strict=False)}
            progress["iteration"] += 1
            progress["samples"] += batch
            progress["wall_s"] += t2 - t0
            record = {
                **progress,
                "collect_s": t1 - t0,
                "update_s": t2 - t1,
                "samples_per_s": batch / (t2 - t0),
                "episode_length_s": len_sum / episodes * env.dt if episodes else None,
                "episode_return": ret_sum / episodes if episodes else None,
                "failures_per_env_step": failed / batch,
                **{f"loss/{k}": v for k, v in losses.items()},
                **logs,
            }
            if kind == "teacher":
                record["action_std"] = alg.get_policy().output_std.mean().item()
            it = progress["iteration"]
            if main:
                for k, v in record.items():
                    if isinstance(v, float) and k not in ("wall_s",):
                        writer.add_scalar(k.lstrip("/"), v, it)
                writer.add_scalar("samples", progress["samples"], it)
                with open(run_dir / "progress.jsonl", "a") as f:
                    f.write(json.dumps(record) + "\n")
                if on_iteration is not None:
                    on_iteration(record)
            bar.update(1)
            bar.set_postfix(
                samples=f"{progress['samples'] / 1e6:.2f}M",
                sps=f"{record['samples_per_s']:.0f}",
                kp_mm=f"{1000 * logs['/metrics/keypoint_error_m']:.0f}",
                fail=f"{record['failures_per_env_step']:.4f}",
            )
            if distributed.any_rank([main and time.monotonic() - last_save >= cfg.checkpoint_every_s], ranks)[0]:
                _save(ckpt_path, kind, cfg, env, alg, progress, ranks)
                last_save = time.monotonic()
        _save(ckpt_path, kind, cfg, env, alg, progress, ranks)
    finally:
        bar.close()
        if writer is not None:
            writer.close()
        env.close()
        for s, handler in old.items():
            signal.signal(s, handler)
    return {**progress, "interrupted": stop.signum}


def _same_env(saved: dict, env: EnvConfig) -> bool:
    """A checkpoint's env config (keys added since it was written take their defaults) equals `env`, up to how the
    physics runs (backend and device: both fill the same state)."""
    try:
        saved = to_dict(from_dict(EnvConfig, saved, "checkpoint env"))
    except (InputError, TypeError):
        return False  # written with keys this version no longer has

    def as_json(config: dict) -> dict:  # tuples and lists alike
        return {k: v for k, v in json.loads(json.dumps(config)).items() if k not in ("backend", "device")}

    return as_json(saved) == as_json(to_dict(env))


def _trim_log(path: Path, iteration: int) -> None:
    """Drop progress lines past `iteration` (a resumed run re-does them)."""
    if not path.is_file():
        return
    lines = [ln for ln in path.read_text().splitlines() if ln and json.loads(ln)["iteration"] <= iteration]
    path.write_text("".join(ln + "\n" for ln in lines))
