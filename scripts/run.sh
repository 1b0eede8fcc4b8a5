#!/usr/bin/env bash
# Set up (scripts/setup.sh), then run the main job on the shipped default mission: compile
# Melas, train modular DDPG with the default settings until a greedy check from the safe starts
# reaches MELAS_UNTIL (default 0.98) or MELAS_TIME (default 15m) runs out, evaluate the best
# policy over the safe start grid, and draw the paths from the paper's landing points and the
# learning curves. Training prints a progress line every 10 s (also into a pipe or a file).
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
TIME="${MELAS_TIME:-15m}"
UNTIL="${MELAS_UNTIL:-0.98}"
rm -rf "$RUN"
echo "== ltlsynth synthesize specs/melas.ltl --map specs/maps/melas.toml --out $RUN --until $UNTIL --time $TIME"
.venv/bin/ltlsynth synthesize specs/melas.ltl --map specs/maps/melas.toml --out "$RUN" \
    --until "$UNTIL" --time "$TIME"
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
