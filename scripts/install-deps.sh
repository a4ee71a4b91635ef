#!/usr/bin/env bash
# Installs with apt only the Debian packages sirvio needs that are missing.
# Idempotent: when everything is present it changes nothing and runs no apt-get update.
#   --fuzz   also clang and libFuzzer for `make fuzz` (test/fuzz), which `make test` does not need.
#   --slurm  also Slurm and munge for the one-node cluster of `make slurm-check`
#            (scripts/slurm-local.sh), which `make test` does not need either.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libceres-dev libsuitesparse-dev
  libopencv-dev libgflags-dev libgoogle-glog-dev libyaml-cpp-dev
  libgdal-dev libgtest-dev libbenchmark-dev
  python3-matplotlib
)
# libclang-rt-14-dev holds the fuzzer and sanitizer runtimes clang links with -fsanitize.
fuzz_packages=(clang-14 libfuzzer-14-dev libclang-rt-14-dev)
# slurm-wlm pulls slurmctld, slurmd and the client commands (sbatch, squeue, sacct ...).
slurm_packages=(slurm-wlm munge)

for arg in "$@"; do
  case "$arg" in
    --fuzz) packages+=("${fuzz_packages[@]}") ;;
    --slurm) packages+=("${slurm_packages[@]}") ;;
    *) echo "install-deps: unknown option $arg (known: --fuzz, --slurm)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

if [[ ${#missing[@]} -eq 0 ]]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
