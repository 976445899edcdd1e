#!/usr/bin/env bash
# Set up .venv and run the main job: writes figures to experiments/results/.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup_env.sh" dev
cd "$ROOT"
exec "$ROOT/.venv/bin/python" -m experiments.fig3_materials "$@"
