#!/usr/bin/env bash
# Build .venv from environment.lock (`make venv`). Does nothing when the lock has not changed
# since the last build; reinstalls the editable package when pyproject.toml has changed.
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-$(command -v python3.11 || command -v python3)}
VENV=${VENV:-.venv}

# pip on our machines warns about each local index folder that it skips; hide only that noise.
pip_quiet() {
  "$VENV/bin/python" -m pip "$@" 2>&1 | { grep -v 'is ignored: it is neither a file nor a directory' || true; }
}

lock_sum=$(sha256sum environment.lock | cut -d' ' -f1)
proj_sum=$(sha256sum pyproject.toml | cut -d' ' -f1)

if [ -x "$VENV/bin/python" ] && [ "$(cat "$VENV/.lock.sha256" 2>/dev/null)" = "$lock_sum" ]; then
  echo "$VENV matches environment.lock"
else
  started=$SECONDS
  count=$(grep -cE '^[A-Za-z0-9_.-]+==' environment.lock)
  echo "building $VENV from environment.lock with $("$PYTHON" --version) (once; later runs reuse it)"
  rm -rf "$VENV"
  echo "  creating the virtual environment"
  "$PYTHON" -m venv "$VENV"
  pip_quiet install --quiet "$(grep -E '^pip==' environment.lock)"
  echo "  installing the $count pinned packages (torch, jupyterlab, ...: 1 to 4 minutes)"
  pip_quiet install --quiet --requirement environment.lock
  rm -f "$VENV/.project.sha256"
  echo "$lock_sum" > "$VENV/.lock.sha256"
  echo "  done in $((SECONDS - started)) s"
fi

if [ "$(cat "$VENV/.project.sha256" 2>/dev/null)" != "$proj_sum" ]; then
  echo "  installing hri_workbench itself (editable)"
  # setuptools' editable build is chatty; its log is shown only when it fails
  if ! "$VENV/bin/python" -m pip install --quiet --no-deps --no-build-isolation --editable . \
      > "$VENV/.editable.log" 2>&1; then
    cat "$VENV/.editable.log" >&2
    exit 1
  fi
  "$VENV/bin/python" -c "import hri_workbench"
  echo "$proj_sum" > "$VENV/.project.sha256"
fi
