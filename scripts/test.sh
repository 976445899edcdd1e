#!/usr/bin/env bash
# Set up .venv and run the default (fast) test suite. Extra args go to pytest.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup_env.sh" dev,rl
cd "$ROOT"
exec "$ROOT/.venv/bin/python" -m pytest -m "not slow" "$@"
