# pre-commit install   (then ruff and ruff-format run on every commit; config in pyproject.toml)
repos:
  - repo: https://github.com/astral-sh/ruff-pre-commit
    rev: v0.8.4
    hooks:
      - id: ruff
        args: [--fix]
      - id: ruff-format
