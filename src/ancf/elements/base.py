"""Element variants: a strain treatment, a form of the material law and a named kernel.

A variant says how its strains are formed, never which material it is made of:

- ``strain``: a :class:`ancf.elements.strains.StrainTreatment`, a sequence of parts. The first
  part forms the Green strain E and its variation dE/de at the quadrature points (Eq. 12-13);
  later parts correct them (assumed covariant shear: ``AssumedShear``) or add enhanced modes
  Gamma whose element parameters are condensed (``EnhancedThickness``). Every part has a NumPy
  form (``strain``, ``geometric``, ``increment``, ``enhanced_modes``) and a compiled form
  (``compiled``: a namedtuple of arrays whose stage functions are registered in
  :mod:`ancf.kernels.stages`).
- ``law(material)``: the law the variant uses for a material; the identity (full 3D law), or
  e.g. the plane-stress form (P48ps = Green strain + ``material.plane_stress()``).
- ``kernel``: "compiled" (the staged numba kernel of :mod:`ancf.kernels.staged`; every part
  must then have a compiled form, checked when the class is defined) or "numpy" (the reference
  kernel only). ``ancf.kernels.COMPILED`` is the one switch that can send every variant to the
  NumPy kernel.

The material law (:mod:`ancf.materials`) gives S(E) and dS/dE at each point from a kernel code
(linear: a 6 x 6 D per point, rotated into the local frame by the ply angle; hyperelastic: from
C = 2E + I). One integration stage (:class:`ancf.elements.bound.ElementSet`, NumPy and
compiled) turns strains and stresses into F_e = int dE^T S dV (Eq. 21), the exact tangent
int dE^T (dS/dE) dE dV + int S : d^2E/de^2 dV and the energy, condensing enhanced parameters
by a local Newton iteration. So strain treatments and laws combine freely.

Adding a variant: one file in ``ancf/elements/`` (found by a package scan, or by the entry point
group ``ancf.elements`` of another package) with

    class MyVariant(ElementVariant):
        name = "P48xyz"                       # what users pass as element=
        strain = P48ans.strain + MyPart()     # a treatment, here extended by one part
        kernel = "compiled"                   # MyPart.compiled must then exist

A new part (e.g. an assumed thickness strain tied at the nodes) subclasses StrainPart with its
NumPy methods, and for the compiled kernel a namedtuple of its arrays registered with
``ancf.kernels.stages.register_stage`` (workspace, element, point, force_point, force_element,
geometric_point, geometric_element functions; see that module). Assembly, solvers and I/O never look at the
variant's name.
"""
from .strains import GreenStrain, StrainTreatment

_REGISTRY = {}
KERNELS = ("compiled", "numpy")


class ElementVariant:
    """Base class of the element variants (see the module docstring)."""

    name = None
    description = ""
    strain = StrainTreatment(GreenStrain())
    kernel = "compiled"

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if cls.kernel not in KERNELS:
            raise TypeError(f"element variant {cls.__name__}: kernel = {cls.kernel!r}, expected one of {KERNELS}")
        if not isinstance(cls.strain, StrainTreatment):
            raise TypeError(f"element variant {cls.__name__}: strain must be a StrainTreatment")
        if cls.kernel == "compiled" and not cls.strain.has_compiled_form:
            missing = [type(p).__name__ for p in cls.strain.parts if p.compiled is None]
            raise TypeError(f"element variant {cls.__name__}: kernel = 'compiled' but the strain parts "
                            f"{missing} have no compiled form; give them one or set kernel = 'numpy'")
        if cls.name:
            _REGISTRY[cls.name] = cls

    def law(self, material):
        """The law this variant uses for ``material`` (the full 3D law by default)."""
        return material

    def uses_k_s(self):
        """True when this variant's law form uses a law's shear correction factor k_s (the
        plane-stress form of P48ps); the 3D forms ignore it."""
        from ..errors import AncfError
        from ..materials import Material
        try:
            soft, stiff = (self.law(Material(1.0, 0.0, k_s=k)).stiffness() for k in (0.5, 1.0))
        except AncfError:
            return False
        return not (soft == stiff).all()

    def __repr__(self):
        return f"<element {self.name}: {self.description}>"


_SCANNED = []


def _registry():
    """Every variant: the modules of this package and the ``ancf.elements`` entry points."""
    if not _SCANNED:
        import importlib
        import pkgutil
        from importlib.metadata import entry_points
        pkg = importlib.import_module(__package__)
        for info in pkgutil.iter_modules(pkg.__path__):
            importlib.import_module(f"{__package__}.{info.name}")
        for ep in entry_points(group="ancf.elements"):
            ep.load()
        _SCANNED.append(True)
    return _REGISTRY


def get_element(name):
    """The registered element variant called ``name`` (an instance)."""
    if isinstance(name, ElementVariant):
        return name
    try:
        return _registry()[name]()
    except KeyError:
        from ..errors import InputError
        raise InputError(f"element {name!r}: unknown; registered variants are "
                         f"{', '.join(sorted(_REGISTRY))}") from None


def element_names():
    """Names of every registered element variant, sorted."""
    return sorted(_registry())
