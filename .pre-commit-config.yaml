# What `make lint` runs, before each commit: `pre-commit install` once (pre-commit itself is not in
# environment.lock: install it with pipx or pip outside .venv). The hooks use the project's own
# .venv (`make venv`), so they check with the pinned ruff and need nothing from the internet.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check (code and notebooks)
        entry: .venv/bin/ruff check --force-exclude
        language: system
        types_or: [python, jupyter]
      - id: ruff-format
        name: ruff format --check (code and notebooks)
        entry: .venv/bin/ruff format --check --force-exclude
        language: system
        types_or: [python, jupyter]
      - id: notebooks-without-outputs
        name: notebooks are committed without outputs
        entry: .venv/bin/hri-workbench check-notebooks
        language: system
        types: [jupyter]
