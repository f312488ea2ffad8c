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


class TimeHistory:
    """Time history: ``t`` (n,), coordinates ``e`` and velocities ``v`` (n, n_dof), energies
    [J] (kinetic, strain, potential = gravity potential, external_work of the other loads,
    dissipated) and positions of the sampled ``points`` (n, n_points, 3)."""

    ENERGY_KEYS = ("kinetic", "strain", "potential", "external_work", "dissipated")

    def __init__(self, model, points=None):
        self.model = model
        self.point_nodes = ([model.mesh.nearest_node(p) for p in points] if points is not None else [])
        self._t, self._e, self._v = [], [], []
        self._energy = {k: [] for k in self.ENERGY_KEYS}
        self.last_e = None
        self.seconds = 0.0
        self.steps = 0
        self.method = None

    def record(self, t, e, v, W_ext, W_diss, sys_):
        model = self.model
        self._t.append(float(t))
        self._e.append(e.copy())
        self._v.append(v.copy())
        en = self._energy
        en["kinetic"].append(0.5 * float(v @ (sys_.M @ v)))
        en["strain"].append(model.strain_energy(e))
        en["potential"].append(-float(sys_.F_grav @ (e - model.e0)))
        en["external_work"].append(float(W_ext))
        en["dissipated"].append(float(W_diss))
        self.last_e = e.copy()

    def finish(self, seconds, steps, method):
        self.seconds += seconds
        self.steps = steps
        self.method = method

    @property
    def t(self):
        return np.array(self._t)

    @property
    def e(self):
        return np.array(self._e)

    @property
    def v(self):
        return np.array(self._v)

    @property
    def energy(self):
        return {k: np.array(v) for k, v in self._energy.items()}

    @property
    def total_energy(self):
        """kinetic + strain + potential - external work + dissipated (constant for an exact solution)."""
        en = self.energy
        return en["kinetic"] + en["strain"] + en["potential"] - en["external_work"] + en["dissipated"]

    def positions(self, node):
        """Position history of ``node``. Shape: (n, 3) [m]"""
        return self.e[:, 12 * node:12 * node + 3]

    @property
    def points(self):
        """Positions of the sampled points. Shape: (n, n_points, 3) [m]"""
        return np.stack([self.positions(n) for n in self.point_nodes], axis=1) if self.point_nodes else None

    # -- files -------------------------------------------------------------------
    def save_npz(self, path):
        """Raw data (t, e, v, energies) as a compressed .npz, written atomically."""
        from .io.atomic import atomic_path
        with atomic_path(path) as tmp:
            with open(tmp, "wb") as fh:
                np.savez_compressed(fh, t=self.t, e=self.e, v=self.v, **self.energy)

    def to_vtk(self, folder, name="plate", every=1, refine=4):
        """A ParaView time series: ``folder/name.pvd`` and one ``.vtu`` per stored step."""
        from .io.vtk import write_series
        return write_series(self.model, folder, name, self.t[::every], self.e[::every], refine=refine)

    def save_checkpoint(self, path, state):
        from .io.atomic import atomic_path
        with atomic_path(path) as tmp:
            with open(tmp, "wb") as fh:
                np.savez(fh, _t=np.array(self._t), _e=np.array(self._e), _v=np.array(self._v),
                         last_e=self.last_e, seconds=self.seconds,
                         **{f"energy_{k}": np.array(v) for k, v in self._energy.items()},
                         **{f"state_{k}": np.asarray(v) for k, v in state.items()})

    def load_checkpoint(self, path):
        with np.load(path) as d:
            self._t = list(d["_t"])
            self._e = list(d["_e"])
            self._v = list(d["_v"])
            self.last_e = d["last_e"].copy()
            self.seconds = float(d["seconds"])
            self._energy = {k: list(d[f"energy_{k}"]) for k in self.ENERGY_KEYS}
            return {k[6:]: (d[k].copy() if d[k].ndim else d[k][()]) for k in d.files if k.startswith("state_")}

    def __repr__(self):
        return (f"TimeHistory({self.method}, {self.steps} steps to t = {self._t[-1]:.4g} s, "
                f"{len(self._t)} stored, {self.seconds:.3g} s)")
