"""Docstring examples and the README's two tours (Python, command line) run as tests, and
the stubs match the compiled module."""
import ast
import doctest
import inspect
import pathlib
import re
import shlex
import shutil

import matplotlib
import numpy as np

matplotlib.use("Agg")

import animcurve
import animcurve._animcurve as core
import animcurve.plot as plot_module
import pytest
from conftest import ROOT, SHARED, cli


def test_docstring_examples():
    finder = doctest.DocTestFinder()
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    tests = finder.find(animcurve, "animcurve") + finder.find(plot_module, "animcurve.plot")
    for name in dir(core):
        obj = getattr(core, name)
        if inspect.isclass(obj) and obj.__doc__:
            tests += finder.find(obj.__doc__, f"animcurve._animcurve.{name}", globs={})
    ran = 0
    for t in tests:
        if t.examples:
            result = runner.run(t)
            ran += result.attempted
            assert result.failed == 0, t.name
    assert ran >= 10, f"only {ran} examples ran"


def test_the_readme_python_tour_runs(tmp_path, monkeypatch):
    # Run as written (its shared-data paths pointed at ../shared/data), so that it cannot
    # go stale, as the README's Rust example is a doctest.
    capture = SHARED / "bvh" / "131_01.bvh"
    if not capture.exists():
        pytest.skip(f"shared data not found at {capture}")
    readme = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", readme, re.S)
    assert len(blocks) == 1, "the README has one Python tour"
    code = blocks[0].replace("../shared/data/", f"{SHARED}/")
    # The tour's library folder: one small capture of the project's own.
    (tmp_path / "lib").mkdir()
    shutil.copy(ROOT / "testdata" / "tiny.bvh", tmp_path / "lib")
    monkeypatch.chdir(tmp_path)
    scope = {}
    with pytest.warns(UserWarning, match="walk.anim: a course .anim has its channels by index"):
        exec(compile(code, "README.md (Python tour)", "exec"), scope)
    # What it says it made is there: the saved fit, and the batch's fitted library.
    assert (tmp_path / "walk.anim").stat().st_size > 0
    assert (tmp_path / "fitted" / "tiny.anim").exists()
    assert scope["poses"].shape == (120, len(scope["clip"]))


def stub_names():
    tree = ast.parse((pathlib.Path(core.__file__).parent / "_animcurve.pyi").read_text())
    classes = {}
    functions = set()
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            classes[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef) and not n.name.startswith("_") or isinstance(n, ast.FunctionDef) and n.name in ("__len__", "__getitem__")}
        elif isinstance(node, ast.FunctionDef):
            functions.add(node.name)
    return classes, functions


def test_stubs_match_the_module():
    classes, functions = stub_names()
    public = {n for n in dir(core) if not n.startswith("_")}
    assert public == set(classes) | functions, "every public name has a stub and every stub a name"
    for name, members in classes.items():
        cls = getattr(core, name)
        runtime = {m for m in dir(cls) if not m.startswith("_")} | ({"__len__"} if hasattr(cls, "__len__") else set()) | ({"__getitem__"} if hasattr(cls, "__getitem__") else set())
        if issubclass(cls, BaseException):
            continue
        assert members == runtime & (members | {m for m in runtime if not m.startswith("__")}), f"{name}: stub {sorted(members ^ runtime)}"


def test_plot_draws_keys_and_tangents():
    ch = animcurve.Channel([animcurve.Key(0, 0), animcurve.Key(1, 1, "flat", "step"), animcurve.Key(2, 0)], after="cycle")
    ax = animcurve.plot(ch)
    assert len(ax.lines) >= 6
    clip = animcurve.Clip({"a": ch, "b": animcurve.Channel.expression("t")})
    ax = animcurve.plot(clip)
    assert ax.get_legend() is not None


def test_plot_draws_a_rotation_track_unrolled_past_half_a_turn():
    # About Z at 170 degrees a second, keyed at 0, 170 and 340 degrees: slerp turns at a
    # constant rate between keys, so the Z angle drawn is 170 t, on past 180.
    about_z = lambda deg: [np.cos(np.radians(deg) / 2), 0.0, 0.0, np.sin(np.radians(deg) / 2)]
    spin = animcurve.RotationChannel([0.0, 1.0, 2.0], [about_z(0), about_z(170), about_z(340)])
    clip = animcurve.Clip({"x": animcurve.Channel([animcurve.Key(0, 0)])}).with_rotation("spin", spin)
    ax = animcurve.plot(clip, channels=["spin"], euler="XYZ", samples=101)
    drawn = {line.get_label(): line for line in ax.lines if not line.get_label().startswith("_")}
    assert sorted(drawn) == ["spin X (deg)", "spin Y (deg)", "spin Z (deg)"]
    t, z = (np.asarray(a, dtype=float) for a in drawn["spin Z (deg)"].get_data())
    inside = ~np.isnan(z)
    assert inside.sum() >= 51 and np.allclose(z[inside], 170 * t[inside], atol=1e-9, rtol=0)
    ax = animcurve.plot(spin)
    w = next(line for line in ax.lines if line.get_label() == "rotation w")
    t, w = (np.asarray(a, dtype=float) for a in w.get_data())
    inside = ~np.isnan(w)
    assert np.allclose(w[inside], np.cos(np.radians(170 * t[inside]) / 2), atol=1e-9, rtol=0)
    with pytest.raises(ValueError, match="euler draws rotation tracks as angles, and none is drawn here"):
        animcurve.plot(clip, channels=["x"], euler="XYZ")


# File names in the command-line tour: what a command reads must exist (the tour's own
# placeholders, like `times.txt`, are not run); what it writes may not yet.
_FILE = re.compile(r"\.(anim|bvh|skel|acz|glb|gltf|usda|csv|png|txt)$")
# Seconds and rates vary from run to run: any number stands for one shown before " s"
# or " M samples/s".
_TIMING = re.compile(r"\d+(?:\\\.\d+)?(?=(?:\\ )+(?:s\b|M\\ samples/s))")


def _shown(line):
    """A shown output line as a pattern: `...` is anything, timings any number."""
    pattern = _TIMING.sub(r"[0-9.]+", re.escape(line)).replace(r"\.\.\.", ".*?")
    return re.compile(pattern + "$")


def test_the_readme_command_line_tour_prints_what_it_shows(tmp_path):
    if not (SHARED / "bvh" / "131_01.bvh").exists():
        pytest.skip(f"shared data not found at {SHARED}")
    block = re.search(r"From the command line:\n\n```console\n(.*?)```", (ROOT / "README.md").read_text(), re.S)
    steps = []
    for line in block.group(1).splitlines():
        if line.startswith("$ "):
            steps.append((re.split(r"\s+#\s", line[2:])[0], []))
        elif line.strip() != "...":
            steps[-1][1].append(line)
    # The tour runs beside ../shared, with the bundled walker in the folder.
    work = tmp_path / "repo"
    work.mkdir()
    (tmp_path / "shared").symlink_to(SHARED.parent)
    for name in ("walker.anim", "walker.skel"):
        shutil.copy(ROOT / "testdata" / name, work)
    ran = 0
    for command, shown in steps:
        args = shlex.split(command)
        assert args[0] == "animcurve", command
        outputs = {a for a, before in zip(args[1:], args) if before in ("-o", "--output")}
        if args[1] == "convert":
            outputs.add([a for a in args[2:] if not a.startswith("-")][1])
        reads = [a.split("#")[0] for a in args[1:] if _FILE.search(a.split("#")[0]) and a not in outputs]
        if args[1] == "view" or not all((work / r).exists() for r in reads):
            assert not shown or args[1] == "view", f"{command}: shows output but cannot run"
            continue
        code, out, err = cli(*args[1:], cwd=work)
        assert code == 0, f"{command}: {err}"
        printed = iter((out + err).splitlines())
        for line in shown:
            expected = _shown(line)
            assert any(expected.match(p) for p in printed), f"{command}: README shows {line!r}; it printed:\n{out}{err}"
        ran += 1
    assert ran >= 15, f"only {ran} of the tour's {len(steps)} commands ran"
