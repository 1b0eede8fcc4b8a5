#!/usr/bin/env bash
# Set up (scripts/setup.sh), then run the whole quality gate: lint, format, layer contract, tests.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
.venv/bin/ruff check .
.venv/bin/ruff format --check .
.venv/bin/lint-imports --no-cache
.venv/bin/python -m pytest "$@"
