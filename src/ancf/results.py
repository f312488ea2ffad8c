"""Result objects: arrays plus a short summary."""
import numpy as np


class StaticResult:
    """Converged static state: coordinates ``e`` (n_dof,), load factors, Newton history."""

    def __init__(self, model, e, history, load_factors, converged, seconds):
        self.model = model
        self.e = e
        self.history = history
        self.load_factors = load_factors
        self.converged = converged
        self.seconds = seconds

    @property
    def iterations(self):
        return sum(len(h["residuals"]) - 1 for h in self.history)

    def position(self, node):
        """Current position r of ``node``. [m]"""
        return self.e[12 * node:12 * node + 3].copy()

    def displacement(self, node):
        """r - r0 of ``node`` (3-vector). [m]"""
        return self.e[12 * node:12 * node + 3] - self.model.e0[12 * node:12 * node + 3]

    def displacements(self):
        """r - r0 of every node. Shape: (n_nodes, 3) [m]"""
        return (self.e - self.model.e0).reshape(-1, 12)[:, :3]

    def __repr__(self):
        u = np.abs(self.displacements()).max()
        kind = "linear" if not self.history else f"{len(self.load_factors)} load steps, {self.iterations} Newton iterations"
        return f"StaticResult({kind}, max |u| = {u:.4g} m, {self.seconds:.3g} s)"
