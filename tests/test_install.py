"""The package outside the checkout: what ``import astar_study`` loads, where it finds the
data, and a wheel of the checkout installed into a fresh virtual environment, run from a
folder outside the checkout (the README quickstart and ``astar-study scen``)."""

from __future__ import annotations

import json
import os
import re
import shutil
import site
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

import astar_study as ast
from astar_study.maps.grids import DATA_ENV

REPO = Path(__file__).resolve().parents[1]
PEERS = ("pyastar2d", "pathfinding", "networkx", "skimage", "tcod", "cstar")

#: What a user's shell would not have: the test run's own path to the checkout.
_CHECKOUT_VARIABLES = ("PYTHONPATH", "PYTHONHOME", "PYTHONSTARTUP", "PYTHONUSERBASE",
                       DATA_ENV)


def _clean_env(**extra) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in _CHECKOUT_VARIABLES}
    env.update(extra)
    return env


def test_import_loads_no_peer_library():
    """The peer benchmark lives in benchmarks/, not in the package: importing the package
    (and its subpackages) imports none of the peers' libraries."""
    code = (
        "import importlib.util, json, sys\n"
        "import astar_study, astar_study.kernels, astar_study.maps, astar_study.study\n"
        "import astar_study.viz\n"
        f"peers = {PEERS!r}\n"
        "print(json.dumps(dict(\n"
        "    loaded=sorted(m for m in sys.modules if m.split('.')[0] in peers),\n"
        "    bench=importlib.util.find_spec('astar_study.bench') is not None,\n"
        "    package=astar_study.__file__)))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=REPO, timeout=300)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert Path(out["package"]).resolve() == Path(ast.__file__).resolve()
    assert out["loaded"] == []
    assert out["bench"] is False


# --------------------------------------------------------------------------- data_path


def test_data_path_finds_the_checkout_from_any_folder_inside_it(monkeypatch):
    monkeypatch.delenv(DATA_ENV, raising=False)
    for folder in (REPO, REPO / "notebooks", REPO / "data" / "movingai"):
        monkeypatch.chdir(folder)
        assert ast.data_path("movingai", "arena.map") == REPO / "data" / "movingai" / "arena.map"


def test_data_path_outside_a_checkout_says_what_to_do(tmp_path, monkeypatch):
    monkeypatch.delenv(DATA_ENV, raising=False)
    (tmp_path / "data").mkdir()  # a data/ folder alone does not make a checkout
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ast.DataNotFoundError, match=f"not inside a clone.*{DATA_ENV}"):
        ast.data_path("movingai", "arena.map")


def test_data_path_follows_the_environment_variable(tmp_path, monkeypatch):
    (tmp_path / "movingai").mkdir()
    (tmp_path / "movingai" / "mine.map").write_text("x")
    monkeypatch.setenv(DATA_ENV, str(tmp_path))
    monkeypatch.chdir(REPO)  # the variable wins over the checkout
    assert ast.data_path("movingai", "mine.map") == tmp_path / "movingai" / "mine.map"
    with pytest.raises(FileNotFoundError, match="arena.map not found"):
        ast.data_path("movingai", "arena.map")
    monkeypatch.setenv(DATA_ENV, str(tmp_path / "missing"))
    with pytest.raises(FileNotFoundError, match=f"{DATA_ENV}=.*is not a directory"):
        ast.data_path("movingai", "mine.map")


# --------------------------------------------------------------------------- the wheel


def _sources(dest: Path) -> Path:
    """The files a build reads, copied from the checkout (so that the build's own
    ``build/`` and ``*.egg-info`` stay out of the checkout, and no stale file there can
    reach the wheel)."""
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy2(REPO / name, dest / name)
    shutil.copytree(REPO / "astar_study", dest / "astar_study",
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    return dest


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """A wheel of the checkout, built by pip as a user would (``pip wheel .``)."""
    src = _sources(tmp_path_factory.mktemp("src"))
    out = tmp_path_factory.mktemp("wheel")
    proc = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q",
                           "-w", str(out), str(src)], capture_output=True, text=True,
                          env=_clean_env(), timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    (path,) = out.glob("astar_study-*.whl")
    return path


@pytest.mark.slow
def test_the_wheel_holds_every_module_and_nothing_else(wheel):
    names = zipfile.ZipFile(wheel).namelist()
    modules = {n for n in names if n.endswith(".py")}
    expected = {p.relative_to(REPO).as_posix() for p in (REPO / "astar_study").rglob("*.py")}
    assert modules == expected  # every subpackage and module, no bench, no tests
    top = {n.split("/")[0] for n in names}
    assert top == {"astar_study", wheel.name.split("-py3")[0] + ".dist-info"}
    entry_points = next(n for n in names if n.endswith("entry_points.txt"))
    assert "astar-study = astar_study.cli:main" in zipfile.ZipFile(wheel).read(
        entry_points).decode()


@pytest.mark.slow
def test_the_wheel_ships_the_data_files(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    # what the package reads at run time: the figures' style, the thesis's transcriptions
    data = {p.relative_to(REPO).as_posix() for p in (REPO / "astar_study").rglob("*")
            if p.is_file() and p.suffix in (".mplstyle", ".csv", ".txt", ".json")}
    assert "astar_study/viz/astar_study.mplstyle" in data
    assert "astar_study/study/data/maps/fig46_ocr.csv" in data
    assert data <= names, sorted(data - names)


def _fresh_venv(root: Path) -> Path:
    """A new virtual environment whose own site-packages is empty, and which sees the
    test run's site-packages after it (the dependencies: numpy, numba, pandas, ...) through
    a ``.pth`` file. A ``.pth`` line only adds a folder to ``sys.path``; the ``.pth``
    files inside that folder (an editable install's hook among them) are not run, so the
    package can come only from the new environment."""
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(root)], check=True,
                   timeout=300)
    python = root / "bin" / "python"
    purelib = subprocess.run([str(python), "-c",
                              "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             capture_output=True, text=True, check=True,
                             env=_clean_env()).stdout.strip()
    shared = dict.fromkeys(site.getsitepackages() + [sysconfig.get_paths()["purelib"]])
    Path(purelib, "_astar_study_test_deps.pth").write_text("\n".join(shared) + "\n")
    return python


def _quickstart() -> str:
    """The README's quickstart: its first Python block that imports the package."""
    blocks = re.findall(r"```python\n(.*?)```", (REPO / "README.md").read_text("utf-8"),
                        re.S)
    return next(b for b in blocks if "import astar_study" in b and "dask" not in b)


@pytest.mark.slow
def test_the_wheel_runs_the_quickstart_and_the_cli_outside_the_checkout(wheel, tmp_path):
    python = _fresh_venv(tmp_path / "venv")
    env = _clean_env(NUMBA_CACHE_DIR=str(tmp_path / "numba_cache"))
    install = subprocess.run(
        [str(python), "-m", "pip", "install", "--no-deps", "--no-index", "--ignore-installed",
         "-q", str(wheel)], capture_output=True, text=True, env=env, timeout=600)
    assert install.returncode == 0, install.stdout + install.stderr
    work = tmp_path / "elsewhere"
    work.mkdir()

    where = subprocess.run([str(python), "-c", "import astar_study; print(astar_study.__file__)"],
                           capture_output=True, text=True, env=env, cwd=work, timeout=300)
    assert where.returncode == 0, where.stderr
    package = Path(where.stdout.strip()).resolve()
    assert package.is_relative_to((tmp_path / "venv").resolve())  # the wheel, not the checkout

    (work / "quickstart.py").write_text(_quickstart())
    quick = subprocess.run([str(python), "quickstart.py"], capture_output=True, text=True,
                           env=env, cwd=work, timeout=900)
    assert quick.returncode == 0, quick.stderr
    assert quick.stdout.startswith("astar True ")

    for name in ("arena.map", "arena.map.scen"):
        shutil.copy2(REPO / "data" / "movingai" / name, work / name)
    scen_lines = (work / "arena.map.scen").read_text().splitlines()[1:]  # after "version 1"
    scenarios = sum(1 for line in scen_lines if line.strip())
    cli = subprocess.run([str(tmp_path / "venv" / "bin" / "astar-study"), "scen", "arena.map",
                          "arena.map.scen"], capture_output=True, text=True, env=env,
                         cwd=work, timeout=900)
    assert cli.returncode == 0, cli.stderr
    # every scenario run, every optimum matched
    assert re.search(rf"^astar\s+{scenarios}\s+1\s", cli.stdout, re.M), cli.stdout
    assert sorted(p.name for p in work.iterdir()) == ["arena.map", "arena.map.scen",
                                                      "quickstart.py"]  # nothing written
