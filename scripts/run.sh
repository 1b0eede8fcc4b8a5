#!/usr/bin/env bash
# Set up (scripts/setup.sh), then run the main job on the shipped default mission: compile
# Melas, train modular DDPG with a few minutes' budget, evaluate it over the safe start grid,
# and draw the paths from the paper's landing points and the learning curves.
# MELAS_TIME (default 5m) sets the training budget; MELAS_CONFIG the DDPG settings.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
echo "== ltlsynth parse specs/melas.ltl"
.venv/bin/ltlsynth parse specs/melas.ltl
echo "== ltlsynth compile specs/melas.ltl --exclusive all -o runs/melas/ldba.svg"
mkdir -p runs/melas
.venv/bin/ltlsynth compile specs/melas.ltl --exclusive all -o runs/melas/ldba.svg
echo "The LDBA picture is at $(pwd)/runs/melas/ldba.svg"

RUN=runs/melas/train  # created (and replaced) by this script only
TIME="${MELAS_TIME:-5m}"
CONFIG="${MELAS_CONFIG:-bench/configs/melas-fast.toml}"
rm -rf "$RUN"
echo "== ltlsynth synthesize specs/melas.ltl --map specs/maps/melas.toml --out $RUN --time $TIME --config $CONFIG"
.venv/bin/ltlsynth synthesize specs/melas.ltl --map specs/maps/melas.toml --out "$RUN" \
    --time "$TIME" --config "$CONFIG"
# the best checkpoint: the best of the greedy checks made during training (eval_every)
echo "== ltlsynth evaluate $RUN --checkpoint best"
.venv/bin/ltlsynth evaluate "$RUN" --checkpoint best
echo "== ltlsynth render $RUN --checkpoint best (the paper's landing points)"
.venv/bin/ltlsynth render "$RUN" --checkpoint best --start 2,2 --start 14,165 --start 113,199 \
    --start 122,113 -o "$RUN/paths.png"
echo "== ltlsynth plot $RUN"
.venv/bin/ltlsynth plot "$RUN" -o "$RUN/curves.png"
echo "Run folder:      $(pwd)/$RUN"
echo "Evaluation:      $(pwd)/$RUN/eval.json"
echo "Paths picture:   $(pwd)/$RUN/paths.png"
echo "Learning curves: $(pwd)/$RUN/curves.png"
