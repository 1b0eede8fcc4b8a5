#!/usr/bin/env bash
# Set up everything ltlsynth needs on a fresh machine: the Graphviz `dot` program (system
# package, installed where missing), a virtual environment in .venv, and the package with
# its dependencies. torch resolves to the local CPU wheel where one lies in /opt/wheels.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v dot >/dev/null 2>&1; then
    echo "setup: installing Graphviz (dot)"
    if command -v apt-get >/dev/null 2>&1; then
        SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
        $SUDO apt-get update -qq
        DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq graphviz >/dev/null
    else
        echo "setup: please install Graphviz (the 'dot' program) with your package manager" >&2
        exit 1
    fi
fi

PY="${PYTHON:-}"
if [ -z "$PY" ]; then
    for cand in python3.11 python3.12 python3.13 python3; do
        if command -v "$cand" >/dev/null 2>&1; then PY="$cand"; break; fi
    done
fi
if [ ! -x .venv/bin/python ]; then
    echo "setup: creating .venv with $PY"
    "$PY" -m venv .venv
fi

PIP=(.venv/bin/python -m pip install --quiet --disable-pip-version-check)
if [ -d /opt/wheels ]; then PIP+=(--find-links /opt/wheels); fi
# Install torch first on its own so the local CPU build is what resolves (never a CUDA download).
if ! .venv/bin/python -c "import torch" >/dev/null 2>&1; then
    echo "setup: installing torch (CPU build)"
    "${PIP[@]}" "torch>=2.2,<2.14"
fi
if ! .venv/bin/python -c "import ltlsynth, lark, cv2, gymnasium, hypothesis, ray" >/dev/null 2>&1 \
   || [ pyproject.toml -nt .venv/.ltlsynth-installed ]; then
    echo "setup: installing ltlsynth and its dependencies"
    "${PIP[@]}" -e ".[dev]"
    touch .venv/.ltlsynth-installed
fi
.venv/bin/python - <<'PY'
import torch
print(f"setup: ready (torch {torch.__version__}, CUDA available: {torch.cuda.is_available()})")
PY
