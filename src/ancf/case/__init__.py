"""TOML case files: schema (validated before anything runs), model building and running."""
from .schema import load_case, validate
from .run import run_case

__all__ = ["load_case", "validate", "run_case"]
