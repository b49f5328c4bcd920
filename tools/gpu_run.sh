#!/usr/bin/env bash
# The prepared GPU run (issue #28 part 2), on a device machine, in the repo root:
#
#   bash tools/gpu_run.sh [BACKEND] [BUDGET_S]
#
# BACKEND: mujoco (default: C MuJoCo on the machine's CPU cores, the policy and its update on the GPU) or warp
# (MuJoCo Warp on the GPU: needs every part of .gpu/warp on the machine, see tools/gpu_stage.sh). BUDGET_S
# (default 540) is the wall time of this whole script; give the call that runs it a timeout_s about 60 s longer.
# It installs the staged wheels (.gpu/wheels) and this repo into /tmp/site, resumes the teacher
# (runs/teacher/latest.pt when carried, else the committed models/policy/checkpoints/teacher_latest.pt), trains
# 4,096 envs (systems/training/teacher_gpu.yaml) until the budget, and writes to $OUT: throughput.json,
# progress.jsonl, teacher_policy.onnx + .json, teacher_gpu_latest.pt and run.log.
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
python3 tools/gpu_train.py --out "$OUT" --backend "$BACKEND" --budget-s $((BUDGET - (SECONDS - T0)))
