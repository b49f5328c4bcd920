#!/usr/bin/env bash
# Stage what the prepared GPU run (tools/gpu_run.sh) installs on a device machine, which reaches no package index:
# the wheels for its Python (3.12, x86-64) that its image lacks, downloaded here into .gpu/ (ignored by git).
#
#   bash tools/gpu_stage.sh            # in the repo root, on a machine that reaches PyPI
#
# .gpu/wheels (MuJoCo, rsl-rl, tensordict, the ONNX exporter's onnx/onnxscript/onnx-ir/ml-dtypes; under 64 MiB) is
# all the `mujoco` backend needs beyond the image's torch and travels in the run's own call. The `warp` backend also needs .gpu/warp: MuJoCo Warp and warp-lang, whose wheel (150 MB) is over what one
# call carries (64 MiB with the working tree), so it is cut into parts of PART_MB that travel one per call.
set -euo pipefail
cd "$(dirname "$0")/.."
PART_MB=${PART_MB:-30}
PLATFORMS=(--platform manylinux_2_28_x86_64 --platform manylinux_2_27_x86_64 --platform manylinux_2_17_x86_64
           --platform manylinux2014_x86_64 --platform manylinux1_x86_64)
download() {  # DIR PACKAGE==VERSION...
  local dir=$1; shift
  python -m pip download -q --no-deps --only-binary=:all: --python-version 3.12 --implementation cp \
    "${PLATFORMS[@]}" -d "$dir" "$@"
}
rm -rf .gpu && mkdir -p .gpu/wheels .gpu/warp
download .gpu/wheels mujoco==4.0.1 mujoco-core==4.0.1 glfw==2.11.1 rsl-rl-lib==5.5.1 tensordict==0.15.7 pyvers==0.2.3 \
  onnx==1.22.0 onnxscript==0.7.2 onnx-ir==1.2.0 ml-dtypes==0.7.0
download .gpu/warp mujoco-warp==4.0.0 warp-lang==1.20.1 etils==1.15.0 absl-py==2.5.1
wheel=$(cd .gpu/warp && ls warp_lang-*.whl)
(cd .gpu/warp && sha256sum "$wheel" > SHA256 && split -b "${PART_MB}M" -d -a 2 "$wheel" "part-" && rm "$wheel")
du -sh .gpu/wheels .gpu/warp/*
