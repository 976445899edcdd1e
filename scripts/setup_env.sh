#!/usr/bin/env bash
# Create or refresh the project's virtual environment in .venv (idempotent).
# Usage: bash scripts/setup_env.sh [extras]   (extras default: dev; e.g. dev,rl)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
EXTRAS="${1:-dev}"
PY="${PYTHON:-python3}"
if [ ! -x "$ROOT/.venv/bin/python" ]; then
    "$PY" -m venv "$ROOT/.venv"
fi

pip_q() {   # quiet pip install that still fails loudly
    local log
    log="$(mktemp)"
    if ! "$ROOT/.venv/bin/python" -m pip install -q --disable-pip-version-check "$@" >"$log" 2>&1; then
        cat "$log"; rm -f "$log"; exit 1
    fi
    grep -v -E "^(WARNING: Location|  )" "$log" || true
    rm -f "$log"
}

pip_q --upgrade pip
if [[ ",$EXTRAS," == *",rl,"* ]]; then
    pip_q "torch==2.13.0"   # the CPU build first, so nothing pulls a multi-GB CUDA build
fi
pip_q -e "$ROOT[$EXTRAS]"
