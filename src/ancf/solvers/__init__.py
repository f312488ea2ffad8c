"""Solvers: sparse linear back ends and the static Newton solver."""
