#!/usr/bin/env bash
# The prepared GPU run (issue #28 part 2), on a device machine, in the repo root. NOT YET RUN ON A GPU: no device
# machine has been lent to this work so far; the first run is its test.
#
#   bash tools/gpu_stage.sh                     # here first, once (a machine that reaches PyPI): the wheels
#   OUT=/some/folder bash tools/gpu_run.sh [BACKEND] [BUDGET_S]
#
# From a session with a device machine: the `run` tool with command "bash tools/gpu_run.sh mujoco 540",
# carry [".gpu/wheels"] and timeout_s 600 (the tracked tree is about 28 MiB, .gpu/wheels 31 MB: within the 64 MiB a
# call carries). The warp backend's warp-lang wheel (144 MB, 5 parts of 30 MB) takes a call per part on a machine
# kept warm between calls, more device time than a 15-minute loan leaves for training; the mujoco backend is the
# one to run first.
#
# BACKEND: mujoco (default: C MuJoCo on the machine's CPU cores, the policy and its update on the GPU) or warp
# (MuJoCo Warp on the GPU: needs every part of .gpu/warp on the machine, see tools/gpu_stage.sh). BUDGET_S
# (default 540) is the wall time of this whole script; give the call that runs it a timeout_s about 60 s longer.
# It installs the staged wheels (.gpu/wheels) and this repo into /tmp/site, resumes the teacher
# (runs/teacher/latest.pt when carried, else the committed models/policy/checkpoints/teacher_latest.pt), trains
# 4,096 envs (systems/training/teacher.yaml's recipe on the GPU, see tools/gpu_train.py) until the budget, and
# writes to $OUT: throughput.json (card, env steps/s), progress.jsonl, teacher_policy.onnx + .json,
# teacher_gpu_latest.pt and run.log.
set -euo pipefail
T0=$SECONDS
: "${OUT:?OUT must name the output folder}"
BACKEND=${1:-mujoco}
BUDGET=${2:-540}
mkdir -p "$OUT"
exec > >(tee "$OUT/run.log") 2>&1
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader || true
python3 --version
mkdir -p /tmp/wheels
cp .gpu/wheels/*.whl /tmp/wheels/
if [ "$BACKEND" = warp ]; then
  cp .gpu/warp/*.whl /tmp/wheels/
  wheel=$(awk '{print $2}' .gpu/warp/SHA256)
  cat .gpu/warp/part-* > "/tmp/wheels/$wheel"
  (cd /tmp/wheels && sha256sum -c "$OLDPWD/.gpu/warp/SHA256")
fi
python3 -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --target /tmp/site /tmp/wheels/*.whl
python3 -m pip install -q --no-index --no-deps --no-build-isolation --ignore-requires-python --no-compile \
  --no-cache-dir --target /tmp/site .
export PYTHONPATH=/tmp/site PYTHONUNBUFFERED=1
echo "installed in $((SECONDS - T0)) s"
# What the image must bring itself (torch with CUDA and the rest of the pyproject's dependencies that training
# imports): name every missing one at once rather than fail minutes into the run.
python3 - "$BACKEND" <<'PY'
import importlib, sys
need = ["torch", "numpy", "scipy", "yaml", "tqdm", "rich", "onnx", "onnxscript", "tensorboard", "mujoco", "rsl_rl",
        "tensordict", "vpa_drake"] + (["warp", "mujoco_warp"] if sys.argv[-1] == "warp" else [])
missing = []
for name in need:
    try:
        importlib.import_module(name)
    except ImportError as err:
        missing.append(f"{name} ({err})")
if missing:
    sys.exit(f"gpu_run: missing on this machine: {'; '.join(missing)} (stage their wheels in .gpu/wheels)")
import torch
if not torch.cuda.is_available():
    sys.exit(f"gpu_run: torch {torch.__version__} sees no CUDA GPU")
print(f"torch {torch.__version__}, {torch.cuda.get_device_name(0)}")
PY
python3 tools/gpu_train.py --out "$OUT" --backend "$BACKEND" --budget-s $((BUDGET - (SECONDS - T0)))
