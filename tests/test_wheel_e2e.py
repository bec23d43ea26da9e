"""roska as users install it: a wheel, installed non-editable, used from an empty directory.

The wheel is built from a copy of the package's files (no stale ``build/`` of the checkout can
leak into it) and installed with ``--no-deps`` into a fresh virtual environment that reuses this
environment's pinned dependencies through a ``.pth`` line (a plain path: the ``.pth`` files of
this environment, the editable install's finder among them, are not run there).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

import pytest

from roska import __version__
from roska.resources import DATA_DIRS, resource_dir

pytestmark = pytest.mark.e2e
ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ("roska", *DATA_DIRS, "pyproject.toml", "README.md", "LICENSE")


def test_resource_dirs_of_a_checkout_are_its_top_level_folders():
    for name in DATA_DIRS:
        assert resource_dir(name) == ROOT / name
    with pytest.raises(ValueError, match="unknown data folder"):
        resource_dir("outputs")


def _run(cmd, cwd, env, timeout=300):
    proc = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, f"{cmd}: {proc.returncode}\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    return proc.stdout


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """``(bin_dir, env)`` of a fresh venv with the wheel of this checkout installed."""
    tmp = tmp_path_factory.mktemp("wheel")
    src = tmp / "src"
    src.mkdir()
    for name in SHIPPED:
        p = ROOT / name
        if p.is_dir():
            shutil.copytree(p, src / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(p, src / name)
    import setuptools

    isolation = [] if int(setuptools.__version__.split(".")[0]) < 77 else ["--no-build-isolation"]
    wheels = tmp / "dist"
    _run([sys.executable, "-m", "pip", "wheel", str(src), "--no-deps", "-q", "-w", str(wheels),
          *isolation], tmp, dict(os.environ))
    (wheel,) = wheels.glob("roska-*.whl")
    env_dir = tmp / "venv"
    venv.create(env_dir, with_pip=False)
    py = env_dir / "bin" / "python"
    site = subprocess.run([py, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          capture_output=True, text=True, check=True).stdout.strip()
    ours = {sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]}
    Path(site, "roska_deps.pth").write_text("\n".join(sorted(ours)) + "\n")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["PATH"] = f"{env_dir / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    _run([sys.executable, "-m", "pip", "--python", str(py), "install", "--no-deps", "-q",
          str(wheel)], tmp, env)
    return env_dir / "bin", env, wheel


def test_the_wheel_carries_configs_prompts_assets_and_the_license(installed):
    import zipfile

    _, _, wheel = installed
    names = zipfile.ZipFile(wheel).namelist()
    for needed in ("roska/conf/config.yaml", "roska/conf/task/ant.yaml",
                   "roska/prompts/initial_system.txt", "roska/envs_assets/isaac_ant.xml"):
        assert needed in names
    meta = zipfile.ZipFile(wheel).read(f"roska-{__version__}.dist-info/METADATA").decode()
    assert "License-Expression: Apache-2.0" in meta
    assert any(n.endswith("licenses/LICENSE") for n in names)


def test_installed_roska_trains_reports_and_checks_from_an_empty_directory(installed, tmp_path):
    bin_dir, env, _ = installed
    work = tmp_path / "empty"
    work.mkdir()
    where = _run([bin_dir / "python", "-c", "import roska, roska.resources as r; "
                  "print(roska.__file__); print(r.resource_dir('conf'))"], work, env).split()
    assert all(Path(p).is_relative_to(bin_dir.parent) for p in where)  # the installed copy
    assert _run([bin_dir / "roska", "--version"], work, env).strip() == f"roska {__version__}"

    out = _run([bin_dir / "roska-train", "task=ant", "scale=smoke"], work, env)
    (run,) = (work / "outputs" / "ant" / "roska").iterdir()
    assert str(run) in out
    assert json.loads((run / "summary.json").read_text())["status"] == "finished"

    _run([bin_dir / "roska-report", "outputs", "--out", "rep"], work, env)
    assert (work / "rep" / "report.md").is_file()

    reward = next((ROOT / "results" / "cpu").glob("ant_*/best/reward.py"))
    shutil.copy2(reward, work / "r.py")
    out = _run([bin_dir / "roska-reward", "check", "--task", "ant", "r.py"], work, env)
    assert out.startswith("accepted: compute_reward(")
