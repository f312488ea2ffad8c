"""Bad output folders, checkpoints, meshes and interrupts: each refused with one line (exit
status 2 from the CLI), and nothing that ancf did not write is ever removed or changed.

The battery is one table: (what the output folder holds before the run, the command, a
fragment of the expected one-line message). Each run must exit with status 2, print one line
on stderr, and leave the folder exactly as it was (every path and every byte)."""
import hashlib
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from ancf.cli.main import main
from conftest import SMALL_STATIC, one_error

ROOT = os.path.join(os.path.dirname(__file__), "..")

STATIC = '\ntitle = "static"' + SMALL_STATIC + "steps = 2\n"


def write(folder, name, text):
    path = folder / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return str(path)


def snapshot(folder):
    """Every path below ``folder`` with its bytes (folders: None, links: their target)."""
    out = {}
    for dirpath, dirs, files in os.walk(folder):
        for d in dirs:
            p = os.path.join(dirpath, d)
            out[os.path.relpath(p, folder)] = ("link", os.readlink(p)) if os.path.islink(p) else None
        for f in files:
            p = os.path.join(dirpath, f)
            out[os.path.relpath(p, folder)] = ("link", os.readlink(p)) if os.path.islink(p) else open(p, "rb").read()
    return out


# -- what the folder holds before the run ----------------------------------------------------
def earlier_run(tmp_path, out):
    """An output folder that ancf wrote (a static run)."""
    assert main(["run", write(tmp_path, "earlier.toml", STATIC), "--out", str(out), "--quiet"]) == 0


def _ancf_plus(*files):
    def setup(tmp_path, out):
        earlier_run(tmp_path, out)
        for f in files:
            if f.endswith("/"):
                (out / f).mkdir(parents=True)
            else:
                write(out, f, "the user's own\n")
    return setup


def _only(*files):
    def setup(tmp_path, out):
        out.mkdir()
        for f in files:
            write(out, f, "the user's own\n")
    return setup


def _edited(name):
    def setup(tmp_path, out):
        earlier_run(tmp_path, out)
        with open(out / name, "a") as fh:
            fh.write(" ")
    return setup


def _legacy_marker(tmp_path, out):
    """The marker an older ancf wrote (text, no manifest): it proves nothing about the files."""
    _only("result.json", "notes.txt")(tmp_path, out)
    write(out, ".ancf-output", "written by ancf; this folder is replaced as a whole by the next run into it\n")


def _link_inside(tmp_path, out):
    earlier_run(tmp_path, out)
    write(tmp_path, "elsewhere/thesis.tex", "precious")
    os.symlink(tmp_path / "elsewhere", out / "linked")


FOLDERS = {
    "ancf output + notes.txt": (_ancf_plus("notes.txt"), "out/notes.txt was not written by ancf"),
    "ancf output + mydata/raw.csv": (_ancf_plus("mydata/raw.csv"), "out/mydata/raw.csv was not written by ancf"),
    "ancf output + vtk/mine.vtu": (_ancf_plus("vtk/mine.vtu"), "out/vtk/mine.vtu was not written by ancf"),
    "ancf output + an empty folder": (_ancf_plus("keep/"), "out/keep was not written by ancf"),
    "ancf output + .tmp- file": (_ancf_plus(".tmp-abc.vtu"), "out/.tmp-abc.vtu was not written by ancf"),
    "ancf output + .stage- folder": (_ancf_plus(".stage-1-x/a.vtu"), "out/.stage-1-x/a.vtu was not written"),
    "ancf output + a link": (_link_inside, "out/linked was not written by ancf"),
    "ancf output, result.json edited": (_edited("result.json"), "out/result.json was changed since ancf wrote it"),
    "ancf output, a png edited": (_edited("load_displacement.png"), "load_displacement.png was changed"),
    "holiday.png + settings.json": (_only("holiday.png", "settings.json"), "out/holiday.png was not written by ancf"),
    "result.json only": (_only("result.json"), "out/result.json was not written by ancf"),
    "old marker without manifest": (_legacy_marker, "out/notes.txt was not written by ancf"),
}

COMMANDS = {
    "run": lambda tmp_path, out: ["run", write(tmp_path, "case.toml", STATIC), "--out", str(out), "--quiet"],
    "example": lambda tmp_path, out: ["example", "pendulum", "--t-end", "0.002", "--mesh", "1", "--out", str(out),
                                      "--quiet"],
    "reproduce": lambda tmp_path, out: ["reproduce", "--quick", "--out", str(out), "--quiet"],
}


@pytest.mark.parametrize("folder", FOLDERS)
def test_a_folder_holding_foreign_files_is_refused_and_kept(folder, tmp_path, capsys):
    setup, needle = FOLDERS[folder]
    out = tmp_path / "out"
    setup(tmp_path, out)
    capsys.readouterr()
    before = snapshot(out)
    assert main(COMMANDS["run"](tmp_path, out)) == 2
    one_error(capsys, "--out", needle, "give a new or empty folder")
    assert snapshot(out) == before
    assert not [n for n in os.listdir(tmp_path) if ".stage-" in n]


@pytest.mark.parametrize("command", ["example", "reproduce"])
@pytest.mark.parametrize("folder", ["ancf output + notes.txt", "holiday.png + settings.json"])
def test_every_command_that_writes_a_folder_refuses_foreign_files(command, folder, tmp_path, capsys):
    setup, needle = FOLDERS[folder]
    out = tmp_path / "out"
    setup(tmp_path, out)
    capsys.readouterr()
    before = snapshot(out)
    assert main(COMMANDS[command](tmp_path, out)) == 2
    one_error(capsys, "--out", needle)
    assert snapshot(out) == before


def test_the_manifest_lists_every_file_with_size_and_sha256(tmp_path):
    out = tmp_path / "out"
    earlier_run(tmp_path, out)
    manifest = json.loads((out / ".ancf-output").read_text())
    on_disk = {k: v for k, v in snapshot(out).items() if k != ".ancf-output"}
    files = {k: v for k, v in on_disk.items() if v is not None}
    assert set(manifest["files"]) == set(files) and "result.json" in files and len(files) > 3
    assert set(manifest["folders"]) == {k for k, v in on_disk.items() if v is None}
    for name, data in files.items():
        assert manifest["files"][name] == {"size": len(data), "sha256": hashlib.sha256(data).hexdigest()}


def test_an_unchanged_ancf_folder_an_empty_one_and_one_with_files_removed_are_replaced(tmp_path, capsys):
    out = tmp_path / "out"
    earlier_run(tmp_path, out)
    (out / "load_displacement.png").unlink()  # a file the user removed: nothing would be lost
    case = write(tmp_path, "case.toml", STATIC.replace("steps = 2", "steps = 3"))
    assert main(["run", case, "--out", str(out), "--quiet"]) == 0
    assert json.loads((out / "result.json").read_text())["load_factors"] == pytest.approx([1 / 3, 2 / 3, 1])
    assert main(["run", case, "--out", str(out), "--quiet"]) == 0  # the folder it wrote itself
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["run", case, "--out", str(empty), "--quiet"]) == 0
    assert (empty / "result.json").exists()
    assert sorted(os.listdir(tmp_path)) == ["case.toml", "earlier.toml", "empty", "out"]


def test_a_foreign_file_put_in_during_the_run_is_kept_and_the_results_go_beside(tmp_path, capsys):
    from ancf.errors import InputError
    from ancf.io.atomic import output_folder
    out = tmp_path / "out"
    earlier_run(tmp_path, out)
    with pytest.raises(InputError, match="notes.txt was not written by ancf .it appeared during the run.") as exc:
        with output_folder(out) as stage:
            write(tmp_path, "out/notes.txt", "written while the run goes")
            write(tmp_path, os.path.join(stage, "result.json"), "{}")
    assert (out / "notes.txt").read_text() == "written while the run goes"
    assert str(tmp_path / "out.1") in str(exc.value)
    assert (tmp_path / "out.1" / "result.json").read_text() == "{}"


# -- a symbolic link as --out ------------------------------------------------------------------
def test_a_linked_out_replaces_the_target_and_keeps_the_link(tmp_path, capsys):
    real = tmp_path / "real"
    real.mkdir()
    link = tmp_path / "link"
    os.symlink(real, link)
    case = write(tmp_path, "case.toml", STATIC)
    for _ in range(2):  # into the empty target, then into the folder ancf wrote
        assert main(["run", case, "--out", str(link), "--quiet"]) == 0
        assert os.path.islink(link) and os.path.realpath(link) == str(real)
        assert (real / "result.json").exists()
        assert sorted(os.listdir(tmp_path)) == ["case.toml", "link", "real"]  # nothing left behind
    write(real, "notes.txt", "mine")
    assert main(["run", case, "--out", str(link), "--quiet"]) == 2
    one_error(capsys, "link/notes.txt was not written by ancf")
    os.remove(link)
    os.symlink(tmp_path / "nowhere", link)
    assert main(["run", case, "--out", str(link), "--quiet"]) == 2
    one_error(capsys, "symbolic link", "does not exist")
    assert not os.path.exists(tmp_path / "nowhere")


# -- staging folders: never left by a failure, removed when a killed process left them ------
def test_a_solver_error_inside_the_block_leaves_no_staging_folder(tmp_path, capsys, monkeypatch):
    import ancf
    out = tmp_path / "out"
    earlier_run(tmp_path, out)
    before = snapshot(out)

    def fail(self, *args, **kwargs):
        raise ancf.SolverError("the factorisation failed (a NaN in the matrix)")
    monkeypatch.setattr(ancf.Model, "solve_static", fail)
    assert main(COMMANDS["run"](tmp_path, out)) == 2
    one_error(capsys, "factorisation failed")
    assert snapshot(out) == before
    assert sorted(os.listdir(tmp_path)) == ["case.toml", "earlier.toml", "out"]


def _dead_pid():
    done = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    return int(done.stdout)


def test_stale_staging_entries_of_dead_processes_are_removed(tmp_path, capsys):
    """A killed process (SIGKILL, a crash in the solver) may leave its staging folder, and an
    older ancf a staging symbolic link: the next run into the same folder removes both."""
    dead = _dead_pid()
    (tmp_path / f".out.stage-{dead}-abc").mkdir()
    write(tmp_path, f".out.stage-{dead}-abc/result.json", "{}")
    (tmp_path / "target").mkdir()
    os.symlink(tmp_path / "target", tmp_path / f".out.stage-{dead}-lnk")
    assert main(["run", write(tmp_path, "case.toml", STATIC), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    assert sorted(os.listdir(tmp_path)) == ["case.toml", "out", "target"]


def test_a_process_killed_inside_the_block_leaves_a_stage_the_next_run_removes(tmp_path):
    code = ("import os, signal, sys\nfrom ancf.io.atomic import output_folder\n"
            f"with output_folder({str(tmp_path / 'out')!r}) as stage:\n"
            "    open(os.path.join(stage, 'result.json'), 'w').close()\n"
            "    os.kill(os.getpid(), signal.SIGKILL)\n")
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "src"))
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True)
    assert done.returncode == -signal.SIGKILL
    assert [n for n in os.listdir(tmp_path) if n.startswith(".out.stage-")]
    assert main(["run", write(tmp_path, "case.toml", STATIC), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    assert sorted(os.listdir(tmp_path)) == ["case.toml", "out"]


# -- checkpoints and --resume ------------------------------------------------------------------
DYNAMIC = """
title = "dynamic"
[geometry]
type = "rectangle"
lx = 0.6
ly = 0.3
nx = 2
ny = 1
thickness = 0.01
[element]
name = "P48"
[material]
E = 1e7
nu = 0.3
rho = 1000
[[constraints]]
nodes = [0]
fix = "r"
[[loads]]
type = "gravity"
[analysis]
type = "dynamic"
t_end = 0.02
dt = 1e-3
checkpoint_every = 10
[output]
every = 5
"""
LONGER = DYNAMIC.replace("t_end = 0.02", "t_end = 0.03")


def _truncate(path):
    data = path.read_bytes()
    path.write_bytes(data[:len(data) // 2])


# (what changes after the checkpoint was written: case text or the checkpoint file, the message)
RESUMES = {
    "g changed": (LONGER.replace('type = "gravity"', 'type = "gravity"\ng = [0, 0, -20]'), "[[loads]] #1 g differs"),
    "E changed": (LONGER.replace("E = 1e7", "E = 2e7"), "[material] E differs"),
    "nu changed": (LONGER.replace("nu = 0.3", "nu = 0.25"), "[material] nu differs"),
    "rho changed": (LONGER.replace("rho = 1000", "rho = 1100"), "[material] rho differs"),
    "thickness changed": (LONGER.replace("thickness = 0.01", "thickness = 0.012"), "[geometry] thickness differs"),
    "element changed": (LONGER.replace('name = "P48"', 'name = "P48ps"'), "[element] name differs"),
    "constraint changed": (LONGER.replace('fix = "r"', 'fix = "all"'), "[[constraints]] #1 fix differs"),
    "load added": (LONGER.replace("[analysis]", '[[loads]]\ntype = "point"\nnode = 5\nforce = [0, 0, 1]\n[analysis]'),
                   "[[loads]] #2 type differs"),
    "method changed": (LONGER.replace("dt = 1e-3", 'dt = 1e-3\nmethod = "hht"'), "[analysis] method differs"),
    "damping added": (LONGER.replace("dt = 1e-3", "dt = 1e-3\nrayleigh = [0.1, 0]"), "[analysis] rayleigh differs"),
    "spin added": (LONGER.replace("dt = 1e-3", "dt = 1e-3\ninitial_spin = [0, 0, 1]"),
                   "[analysis] initial_spin differs"),
    "checkpoint truncated": (_truncate, "not a readable checkpoint of ancf (truncated or damaged: BadZipFile"),
    "checkpoint empty": (lambda p: p.write_bytes(b""), "not a readable checkpoint of ancf"),
    "checkpoint garbage": (lambda p: p.write_bytes(b"PK\x03\x04" + b"x" * 100), "not a readable checkpoint"),
}


@pytest.fixture(scope="module")
def checkpointed(tmp_path_factory):
    """An output folder and its checkpoint at t = 0.02 s."""
    base = tmp_path_factory.mktemp("ckpt")
    assert main(["run", write(base, "dyn.toml", DYNAMIC), "--out", str(base / "out"), "--quiet"]) == 0
    return base


def _copy_checkpointed(src, dst):
    import shutil
    shutil.copytree(src / "out", dst / "out")
    shutil.copy(src / "out.checkpoint.npz", dst / "out.checkpoint.npz")
    return dst / "out", dst / "out.checkpoint.npz"


@pytest.mark.parametrize("change", RESUMES)
def test_a_resume_of_another_problem_or_a_damaged_checkpoint_is_refused(change, checkpointed, tmp_path, capsys):
    out, ckpt = _copy_checkpointed(checkpointed, tmp_path)
    what, needle = RESUMES[change]
    if callable(what):
        what(ckpt)
        what = LONGER
    before, ckpt_before = snapshot(out), ckpt.read_bytes()
    capsys.readouterr()
    assert main(["run", write(tmp_path, "dyn.toml", what), "--out", str(out), "--quiet", "--resume"]) == 2
    one_error(capsys, "--resume", needle)
    assert snapshot(out) == before and ckpt.read_bytes() == ckpt_before


@pytest.mark.parametrize("change", ["t_end", "output every", "checkpoint_every"])
def test_a_resume_may_change_t_end_the_output_and_the_checkpoint_interval(change, checkpointed, tmp_path):
    out, ckpt = _copy_checkpointed(checkpointed, tmp_path)
    text = {"t_end": LONGER, "output every": LONGER.replace("every = 5", "every = 2"),
            "checkpoint_every": LONGER.replace("checkpoint_every = 10", "checkpoint_every = 5")}[change]
    assert main(["run", write(tmp_path, "dyn.toml", text), "--out", str(out), "--quiet", "--resume"]) == 0
    result = json.loads((out / "result.json").read_text())
    assert result["t_end"] == pytest.approx(0.03) and result["steps"] == 30


def test_a_checkpoint_without_a_case_fingerprint_is_refused(checkpointed, tmp_path, capsys):
    """A checkpoint of an older ancf (or of the Python API) cannot show that it is this case's."""
    out, ckpt = _copy_checkpointed(checkpointed, tmp_path)
    with np.load(ckpt) as d:
        fields = {k: d[k] for k in d.files if k != "json_fingerprint"}
    with open(ckpt, "wb") as fh:
        np.savez(fh, **fields)
    assert main(["run", write(tmp_path, "dyn.toml", LONGER), "--out", str(out), "--quiet", "--resume"]) == 2
    one_error(capsys, "--resume", "holds no fingerprint of a case")


def _pendulum(E=1e5, g=(0, 0, -9.81), nx=2):
    import ancf
    mesh = ancf.rectangle(0.6, 0.3, nx, 1, 0.01)
    model = ancf.Model(mesh, ancf.Material(E, 0.3, rho=7810.0))
    model.fix([0], "r")
    model.add_gravity(g)
    return model


# (the model of the resumed run, the options, the expected fragment of the InputError)
API_RESUMES = {
    "E": (lambda: _pendulum(E=2e5), {}, "material parameters differs"),
    "g": (lambda: _pendulum(g=(0, 0, -20)), {}, "gravity differs"),
    "mesh": (lambda: _pendulum(nx=3), {}, "coordinates"),
    "dt": (lambda: _pendulum(), {"dt": 2e-3}, "dt"),
    "damping": (lambda: _pendulum(), {"rayleigh": (0.1, 0.0)}, "damping differs"),
    "truncated": (lambda: _pendulum(), {"truncate": True}, "not a readable checkpoint"),
}


@pytest.mark.parametrize("change", API_RESUMES)
def test_the_api_refuses_a_resume_of_another_problem(change, tmp_path):
    import ancf
    ckpt = tmp_path / "c.npz"
    _pendulum().integrate(0.01, 1e-3, checkpoint=str(ckpt), checkpoint_every=5)
    make, options, needle = API_RESUMES[change]
    options = dict(options)
    if options.pop("truncate", False):
        _truncate(ckpt)
    dt = options.pop("dt", 1e-3)
    with pytest.raises(ancf.InputError, match=needle.replace("(", r"\(")) as exc:
        make().integrate(0.02, dt, resume=str(ckpt), **options)
    assert "\n" not in str(exc.value)


def test_the_api_resume_of_the_same_problem_continues_the_run(tmp_path):
    """The fingerprint of a rebuilt, identical model matches: the resume runs and ends where an
    uninterrupted run ends (to the Newton tolerance 1e-8 of the default integrator)."""
    ckpt = tmp_path / "c.npz"
    _pendulum().integrate(0.01, 1e-3, checkpoint=str(ckpt), checkpoint_every=5)
    resumed = _pendulum().integrate(0.02, 1e-3, resume=str(ckpt))
    whole = _pendulum().integrate(0.02, 1e-3)
    assert resumed.steps == whole.steps == 20
    moved = np.abs(whole.e[-1] - whole.e[0]).max()
    assert moved > 1e-3
    assert np.abs(resumed.e[-1] - whole.e[-1]).max() < 1e-8 * moved


# -- mesh files that are no meshes ---------------------------------------------------------------
GMSH = STATIC.replace('type = "rectangle"\nlx = 1.0\nly = 0.5\nnx = 2\nny = 1', 'type = "gmsh"\nfile = "MESH"')

# (the mesh file's name, its content (None: not there; "/": a folder), the expected fragment)
MESH_FILES = {
    "text": ("bad.msh", b"garbage\nnot a mesh\n", "[geometry] file = 'bad.msh': not a readable Gmsh/meshio mesh"),
    "binary": ("bin.msh", bytes(range(256)) * 3, "[geometry] file = 'bin.msh': not a readable Gmsh/meshio mesh"),
    "a header only": ("head.msh", b"$MeshFormat\n", "[geometry] file = 'head.msh': not a readable Gmsh/meshio mesh"),
    "empty": ("empty.msh", b"", "[geometry] file = 'empty.msh': not a readable Gmsh/meshio mesh"),
    "unknown kind": ("mesh.txt", b"1 2 3\n", "[geometry] file = 'mesh.txt': not a readable Gmsh/meshio mesh"),
    "missing": ("nowhere.msh", None, "[geometry] file = 'nowhere.msh': cannot read it: no such file"),
    "a folder": ("folder.msh", "/", "[geometry] file = 'folder.msh': cannot read it: is a folder"),
}


@pytest.mark.parametrize("kind", MESH_FILES)
def test_a_mesh_file_that_is_no_mesh_gives_one_line(kind, tmp_path, capfd):
    name, content, needle = MESH_FILES[kind]
    if content == "/":
        (tmp_path / name).mkdir()
    elif content is not None:
        write(tmp_path, name, content)
    case = write(tmp_path, "case.toml", GMSH.replace("MESH", name))
    out = tmp_path / "out"
    earlier_run(tmp_path, out)
    before = snapshot(out)
    capfd.readouterr()
    assert main(["run", case, "--out", str(out), "--quiet"]) == 2
    captured = capfd.readouterr()
    assert captured.out == ""
    assert captured.err.count("\n") == 1 and f"{case}: {needle}" in captured.err, captured.err
    assert snapshot(out) == before


def test_the_example_mesh_file_still_reads(tmp_path):
    import shutil
    shutil.copy(os.path.join(ROOT, "examples", "patch.msh"), tmp_path / "patch.msh")
    case = write(tmp_path, "case.toml", GMSH.replace("MESH", "patch.msh"))
    assert main(["run", case, "--out", str(tmp_path / "out"), "--quiet"]) == 0
    assert json.loads((tmp_path / "out" / "result.json").read_text())["elements"] > 4


# -- Ctrl-C and SIGTERM while the command is still importing ----------------------------------
def _mapped(pid, name):
    try:
        with open(f"/proc/{pid}/maps") as fh:
            return name in fh.read()
    except OSError:
        return False


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs /proc to see the imports")
@pytest.mark.parametrize("how", ["entry point", "-m"])
@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)], ids=["SIGINT", "SIGTERM"])
def test_a_signal_during_the_imports_gives_one_line(sig, code, how, tmp_path):
    """The signal comes while NumPy is being loaded (its extension is mapped into the process),
    long before any work: one line, exit 130 / 143, nothing written."""
    case = write(tmp_path, "case.toml", STATIC)
    start = (["-c", "import sys; from ancf.cli.main import main; sys.exit(main())"] if how == "entry point"
             else ["-m", "ancf.cli.main"])
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "src"))
    proc = subprocess.Popen([sys.executable, *start, "run", case, "--out", str(tmp_path / "out"), "--quiet"],
                            cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0 = time.time()
    while not _mapped(proc.pid, "_multiarray_umath"):
        assert proc.poll() is None, proc.communicate()
        assert time.time() - t0 < 60
        time.sleep(0.001)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == code, err
    assert err.count("\n") <= 1 and "Traceback" not in err, err
    assert f"interrupted by {signal.Signals(sig).name}" in err
    assert sorted(os.listdir(tmp_path)) == ["case.toml"]


def test_importing_the_command_loads_no_numerics():
    """The entry point's module imports (nearly) nothing: NumPy, SciPy, Numba and the solvers
    are imported inside main(), under its signal handler."""
    code = ("import sys; import ancf.cli.main; "
            "print(sorted(m for m in ('numpy', 'scipy', 'numba', 'meshio', 'ancf.model') if m in sys.modules))")
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "src"))
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert done.stdout.strip() == "[]", done


def test_the_package_still_offers_every_public_name():
    import ancf
    for name in ancf.__all__:
        assert getattr(ancf, name) is not None
    assert isinstance(ancf.Model(ancf.rectangle(1, 1, 1, 1, 0.01), ancf.Material(1e9, 0.3)), ancf.Model)
    with pytest.raises(AttributeError, match="no attribute 'Modell'"):
        ancf.Modell


def test_an_interrupt_wrapped_by_another_exception_gives_one_line(monkeypatch, capsys):
    """A Ctrl-C that lands in a class body's __set_name__ during an import reaches the entry point
    as a RuntimeError caused by KeyboardInterrupt (seen in 1 of 10 runs at 0.2 s): still one line
    and exit 130; any other RuntimeError is not taken for an interrupt."""
    import types
    import ancf.cli.main as cli

    def run(exc):
        def func(args):
            raise exc
        parser = types.SimpleNamespace(parse_args=lambda argv: types.SimpleNamespace(command="run", func=func))
        monkeypatch.setattr(cli, "build_parser", lambda: parser)
        return cli.main([])

    wrapped = RuntimeError("Error calling __set_name__ on 'cached_property' instance")
    wrapped.__cause__ = KeyboardInterrupt()
    assert run(wrapped) == 130
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "interrupted by SIGINT" in err, err
    with pytest.raises(RuntimeError, match="unrelated"):
        run(RuntimeError("unrelated"))
