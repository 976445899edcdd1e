#!/usr/bin/env bash
# Set up .venv and run the main job: a Bend-v0 episode rendered to experiments/results/demo_bend_v0.gif/.png (plus the Fig. 3 material figures)..
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup_env.sh" dev
cd "$ROOT"
"$ROOT/.venv/bin/python" -m experiments.fig3_materials
exec "$ROOT/.venv/bin/python" -m experiments.demo_env "$@"
