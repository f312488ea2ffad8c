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

ROOT = os.path.join(os.path.dirname(__file__), "..")

STATIC = """
title = "static"
[geometry]
type = "rectangle"
lx = 1.0
ly = 0.5
nx = 2
ny = 1
thickness = 0.01
[material]
E = 1e9
nu = 0.3
rho = 1000
[[constraints]]
edge = "x0"
fix = "all"
[[loads]]
type = "point"
node = 2
force = [0, 0, -1]
[analysis]
type = "static"
steps = 2
"""


def write(folder, name, text):
    path = folder / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return str(path)


def one_error(capsys, *needles):
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "error:" in err, err
    for n in needles:
        assert n in err, err
    return err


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
