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


class ModalResult:
    """Modes: ``omega`` [rad/s], ``hz`` [Hz], mass-normalised ``shapes`` (n_dof, n_modes), the
    first ``n_rigid`` being rigid-body modes (omega reported as computed, ~0)."""

    def __init__(self, model, eigenvalues, shapes, n_rigid, e, seconds):
        self.model = model
        self.eigenvalues = eigenvalues
        self.omega = np.sqrt(np.abs(eigenvalues)) * np.sign(eigenvalues)
        self.hz = self.omega / (2 * np.pi)
        self.shapes = shapes
        self.n_rigid = n_rigid
        self.e = e
        self.seconds = seconds
        self.rigid = np.arange(len(eigenvalues)) < n_rigid
        self._classes = None

    @property
    def elastic_omega(self):
        return self.omega[~self.rigid]

    @property
    def classes(self):
        """Class of each mode: rigid, bending, twisting, in-plane, transverse shear, thickness."""
        if self._classes is None:
            from .postprocess import classify_modes
            self._classes = classify_modes(self)
        return self._classes

    def rows(self):
        return [{"index": i + 1, "omega": float(w), "hz": float(f), "class": c}
                for i, (w, f, c) in enumerate(zip(self.omega, self.hz, self.classes))]

    def __repr__(self):
        el = self.elastic_omega
        first = f", first elastic {el[0]:.6g} rad/s" if len(el) else ""
        return f"ModalResult({len(self.omega)} modes, {self.n_rigid} rigid{first}, {self.seconds:.3g} s)"
