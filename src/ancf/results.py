"""Result objects: arrays plus a short summary."""
import zipfile
import zlib

import numpy as np

#: what reading a truncated or damaged checkpoint (.npz) can raise
CHECKPOINT_ERRORS = (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile, zlib.error)


class LinearState(np.ndarray):
    """The coordinates e of a linear analysis: an ndarray that says ``linear = True``, so that
    ``ancf.postprocess.evaluate(model, result.e, ...)`` and the VTK writers report the
    linearised strain and stress of such a state even when given the bare array."""

    linear = True


def is_linear(e):
    """True for the coordinates (or result) of a linear analysis."""
    return bool(getattr(e, "linear", False))


class StaticResult:
    """Static state: coordinates ``e`` (n_dof,), the load factors reached, the Newton history
    (one entry per attempted step: load factor, residuals, converged), ``converged`` (False
    only when ``raise_on_failure=False`` let a failed solve return its last converged state),
    the solver's ``counters`` (steps, cut-backs, iterations, factorisations, ...) and
    ``linear``: True for a linear analysis (K_0 u = F), whose strains and stresses are the
    linearised ones (:meth:`strains_and_stresses`, :meth:`to_vtk`, ``ancf.postprocess.evaluate``)."""

    def __init__(self, model, e, history, load_factors, converged, seconds, counters=None, linear=False):
        self.model = model
        self.linear = bool(linear)
        self.e = np.asarray(e).view(LinearState) if self.linear else e
        self.history = history
        self.load_factors = load_factors
        self.converged = converged
        self.seconds = seconds
        self.counters = counters

    @property
    def load_factor(self):
        """The last load factor reached (1 when converged)."""
        return self.load_factors[-1] if self.load_factors else 0.0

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

    def strains_and_stresses(self):
        """Strain E and 2nd Piola-Kirchhoff stress S at the quadrature points, local frame: the
        Green strain and S(E), or for a linear result E_lin = dE/de|_e0 . (e - e0) and
        S = D_0 E_lin. Shape: (e, q, 6) each [-], [Pa]"""
        model = getattr(self.model, "plate", self.model)  # the plate of a mechanism
        return model.strains_and_stresses(self.e[:model.n_dof], linear=self.linear)

    def to_vtk(self, path, refine=4):
        """The state as one ParaView .vtu file (:func:`ancf.io.vtk.write_vtu`; linearised strains
        and stresses for a linear result)."""
        from .io.vtk import write_vtu
        model = getattr(self.model, "plate", self.model)
        write_vtu(model, path, self.e[:model.n_dof], refine=refine, linear=self.linear)
        return path

    def __repr__(self):
        u = np.abs(self.displacements()).max()
        kind = "linear" if not self.history else f"{len(self.load_factors)} load steps, {self.iterations} Newton iterations"
        if not self.converged:
            kind += f", NOT CONVERGED beyond load factor {self.load_factor:.4g}"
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
        self.seconds = 0.0
        self.steps = 0
        self.method = None
        self.counters = None

    def record(self, t, e, v, W_ext, W_diss, dynamics):
        """Store a state; ``dynamics`` provides the mass matrix ``M`` and the gravity force ``F_grav``."""
        model = self.model
        self._t.append(float(t))
        self._e.append(e.copy())
        self._v.append(v.copy())
        en = self._energy
        en["kinetic"].append(0.5 * float(v @ (dynamics.M @ v)))
        en["strain"].append(model.strain_energy(e))
        en["potential"].append(-float(dynamics.F_grav @ (e - model.e0)))
        en["external_work"].append(float(W_ext))
        en["dissipated"].append(float(W_diss))

    def finish(self, seconds, steps, method, counters=None):
        self.seconds += seconds
        self.steps = steps
        self.method = method
        self.counters = counters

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
        """The history so far and the integrator's ``state`` (arrays, numbers, dicts) in one
        .npz, written atomically."""
        import json

        from .io.atomic import atomic_path
        fields = {}
        for k, v in state.items():
            if isinstance(v, dict):
                fields[f"json_{k}"] = np.array(json.dumps(v))
            else:
                fields[f"state_{k}"] = np.asarray(v)
        with atomic_path(path) as tmp:
            with open(tmp, "wb") as fh:
                np.savez(fh, _t=np.array(self._t), _e=np.array(self._e), _v=np.array(self._v),
                         seconds=self.seconds, **{f"energy_{k}": np.array(v) for k, v in self._energy.items()},
                         **fields)

    def load_checkpoint(self, path):
        """Restore the history from a checkpoint; returns the integrator's state."""
        import json

        from .errors import InputError
        try:
            with np.load(path) as d:
                if "_t" not in d.files or "state_t" not in d.files:
                    raise InputError(f"resume = {str(path)!r}: not an ancf checkpoint")
                t, e, v = list(d["_t"]), list(d["_e"]), list(d["_v"])
                seconds = float(d["seconds"])
                energy = {k: list(d[f"energy_{k}"]) for k in self.ENERGY_KEYS}
                state = {k[6:]: (d[k].copy() if d[k].ndim else d[k][()]) for k in d.files if k.startswith("state_")}
                state.update({k[5:]: json.loads(str(d[k][()])) for k in d.files if k.startswith("json_")})
        except InputError:
            raise
        except CHECKPOINT_ERRORS as exc:
            raise InputError(f"resume = {str(path)!r}: not a readable checkpoint (truncated or damaged: "
                             f"{type(exc).__name__}: {exc})") from None
        self._t, self._e, self._v, self.seconds, self._energy = t, e, v, seconds, energy
        return state

    def __repr__(self):
        return (f"TimeHistory({self.method}, {self.steps} steps to t = {self._t[-1]:.4g} s, "
                f"{len(self._t)} stored, {self.seconds:.3g} s)")


class PathResult:
    """An equilibrium path (:func:`ancf.solvers.path.solve_path`): ``load_factors`` (n,) and
    ``states`` (n, n_dof), state 0 the start; ``negative_pivots`` (n,): negative eigenvalues
    of the tangent stiffness at each state (PARDISO's and SuperLU's inertia; -1 where the
    linear solver does not tell), which changes at limit and bifurcation points;
    ``iterations`` (n,): Newton corrections of each step; ``history``: every attempted step
    (load factor, residuals, converged); ``stopped``: "load_factor", "displacement",
    "max_steps" or "not converged"; ``counters`` (steps, cut-backs, iterations,
    factorisations, ...); ``control`` and ``coordinate`` (the global index of the controlled
    or monitored coordinate, or None); ``at``: the indices of the states on the load factors
    asked for with ``at=``."""

    def __init__(self, model, load_factors, states, negative_pivots, iterations, history, converged, stopped,
                 control, coordinate, seconds, counters, at=()):
        self.model = model
        self.load_factors = np.asarray(load_factors, dtype=float)
        self.states = np.asarray(states, dtype=float)
        self.negative_pivots = np.array([-1 if p is None else int(p) for p in negative_pivots], dtype=int)
        self.iterations = np.asarray(iterations, dtype=int)
        self.history = history
        self.converged = converged
        self.stopped = stopped
        self.control = control
        self.coordinate = coordinate
        self.seconds = seconds
        self.counters = counters
        self.at = [int(i) for i in at]

    def __len__(self):
        return len(self.load_factors)

    @property
    def e(self):
        """The last state (n_dof,)."""
        return self.states[-1]

    @property
    def load_factor(self):
        return float(self.load_factors[-1])

    def displacement(self, node, state=-1):
        """r - r0 of ``node`` at ``state`` (an index, default the last). [m]"""
        n = int(node)
        return self.states[state, 12 * n:12 * n + 3] - self.model.e0[12 * n:12 * n + 3]

    def displacements(self, node):
        """r - r0 of ``node`` along the path. Shape: (n, 3) [m]"""
        n = int(node)
        return self.states[:, 12 * n:12 * n + 3] - self.model.e0[12 * n:12 * n + 3]

    def values(self, node=None, name=None):
        """The change of one coordinate (``name`` of ancf.constraints.NAMES, at ``node``;
        default the controlled or monitored one) along the path. Shape: (n,)"""
        if node is None:
            if self.coordinate is None:
                raise ValueError("values(): give node= and name= (the path has no monitored coordinate)")
            d = self.coordinate
        else:
            from .constraints import coordinate_offsets
            d = 12 * int(node) + coordinate_offsets(name or "r3")[0]
        return self.states[:, d] - self.model.e0[d]

    def limit_points(self):
        """Indices of the states where the load factor has a local extremum along the path
        (limit points, to the sampling of the path)."""
        lam = self.load_factors
        d = np.diff(lam)
        return np.flatnonzero(d[:-1] * d[1:] < 0) + 1

    def stability_changes(self):
        """Indices of the states whose number of negative pivots differs from the state before."""
        p = self.negative_pivots
        return np.flatnonzero((p[1:] != p[:-1]) & (p[1:] >= 0) & (p[:-1] >= 0)) + 1

    def plot(self, path=None, node=None, name=None, reference=None, label="ancf", xlabel=None,
             ylabel="load factor", title=None, scale=1.0, ax=None):
        """Load-displacement curve: the load factor (times ``scale``) against the change of a
        coordinate (default the controlled or monitored one; ``node``/``name`` pick another),
        states with a negative pivot count above the first marked; ``reference``: optional
        (x, y) arrays drawn beside it (a published curve). Written to ``path`` (PNG,
        atomically) when given; returns the figure."""
        from .plot import _plt, _save
        plt = _plt()
        u = self.values(node, name)
        if ax is None:
            fig, ax = plt.subplots(figsize=(5.5, 4.0))
        else:
            fig = ax.figure
        lam = scale * self.load_factors
        ax.plot(u, lam, "-", color="tab:blue", lw=1.2, label=label)
        ok = self.negative_pivots >= 0
        unstable = ok & (self.negative_pivots > self.negative_pivots[0])
        ax.plot(u[~unstable], lam[~unstable], ".", color="tab:blue", ms=4)
        if unstable.any():
            ax.plot(u[unstable], lam[unstable], "x", color="tab:red", ms=4, label="unstable (negative pivots)")
        if reference is not None:
            ax.plot(reference[0], reference[1], "o", mfc="none", color="k", ms=4, label="reference")
        d = self.coordinate if node is None else None
        from .constraints import NAMES
        what = (f"node {d // 12} {NAMES[d % 12]}" if d is not None else f"node {node} {name or 'r3'}")
        ax.set_xlabel(xlabel or f"displacement {what} [m]")
        ax.set_ylabel(ylabel)
        if title:
            ax.set_title(title)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        if path is not None:
            _save(fig, path)
        return fig

    def to_vtk(self, folder, name="path", every=1, refine=4):
        """A ParaView series of the states (time = state index): ``folder/name.pvd``."""
        from .io.vtk import write_series
        idx = np.arange(0, len(self), every)
        return write_series(self.model, folder, name, idx.astype(float), self.states[idx], refine=refine)

    def rows(self, node=None, name=None):
        """One dict per state: index, load factor, negative pivots, iterations, and the change
        of the monitored coordinate (if any)."""
        u = None
        if node is not None or self.coordinate is not None:
            u = self.values(node, name)
        return [{"state": i, "load_factor": float(lam), "negative_pivots": int(p), "iterations": int(n),
                 **({} if u is None else {"displacement": float(u[i])})}
                for i, (lam, p, n) in enumerate(zip(self.load_factors, self.negative_pivots, self.iterations))]

    def __repr__(self):
        state = "" if self.converged else ", NOT CONVERGED"
        return (f"PathResult({self.control}, {len(self) - 1} steps to load factor {self.load_factor:.4g}, "
                f"stopped at {self.stopped}{state}, {int(self.iterations.sum())} Newton iterations, "
                f"{self.seconds:.3g} s)")


class BucklingResult:
    """Linearised buckling (:func:`ancf.solvers.buckling.solve_buckling`): ``load_factors``
    (k,) ascending, the factors of the load at which (K_0 + lambda K_sigma) phi = 0, counted
    from the state ``e`` at ``base`` (so the critical loads are base + lambda times the
    model's loads); ``shapes`` (n_dof, k): the mode shapes, scaled to a largest position
    component of 1 (zero on fixed coordinates); ``negative_pivots`` of K_0."""

    def __init__(self, model, load_factors, shapes, e, base, negative_pivots, seconds, counters=None):
        self.model = model
        self.load_factors = np.asarray(load_factors, dtype=float)
        self.shapes = np.asarray(shapes, dtype=float)
        self.e = e
        self.base = float(base)
        self.negative_pivots = negative_pivots
        self.seconds = seconds
        self.counters = counters

    @property
    def critical_loads(self):
        """base + load_factors: the total load factors at buckling."""
        return self.base + self.load_factors

    def state(self, i, amplitude):
        """e + amplitude * shape i: a buckled configuration for drawing (amplitude in m)."""
        return self.e + amplitude * self.shapes[:, i]

    def rows(self):
        return [{"index": i + 1, "load_factor": float(l)} for i, l in enumerate(self.load_factors)]

    def to_vtk(self, folder, name="buckling", amplitude=None, refine=4):
        """A ParaView series with one buckled shape per mode (time = mode number):
        ``folder/name.pvd``; ``amplitude`` default a tenth of the model's size [m]."""
        from .io.vtk import write_series
        amp = self._amplitude(amplitude)
        es = [self.state(i, amp) for i in range(self.shapes.shape[1])]
        return write_series(self.model, folder, name, np.arange(1.0, len(es) + 1), es, refine=refine)

    def plot(self, path, indices=None, amplitude=0.15):
        """A panel of the mode shapes (the modal panel of :func:`ancf.plot.mode_panel`) with
        their load factors."""
        from .plot import mode_panel
        idx = list(range(min(len(self.load_factors), 8))) if indices is None else list(indices)
        mode_panel(self, idx, path, [f"mode {i + 1}: load factor {self.load_factors[i]:.5g}" for i in idx],
                   amplitude=amplitude)

    def _amplitude(self, amplitude):
        if amplitude is not None:
            return float(amplitude)
        return 0.1 * float(np.ptp(self.model.mesh.nodes, axis=0).max())

    def __repr__(self):
        first = f", first {self.load_factors[0]:.6g}" if len(self.load_factors) else ""
        return f"BucklingResult({len(self.load_factors)} load factors{first}, {self.seconds:.3g} s)"
