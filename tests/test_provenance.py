"""source_commit: the commit of the checkout a run ran, and where it is unknown."""

import shutil
import subprocess
from pathlib import Path

import pytest

import roska
from roska.provenance import DIRTY, source_commit

pytestmark = pytest.mark.skipif(shutil.which("git") is None, reason="needs git")


def _git(root, *args):
    return subprocess.run(["git", "-C", str(root), *args], check=True, capture_output=True,
                          text=True).stdout.strip()


def _repo(tmp_path):
    root = tmp_path / "checkout"
    (root / "roska").mkdir(parents=True)
    (root / "roska" / "x.py").write_text("A = 1\n")
    (root / "notes.txt").write_text("not source\n")
    _git(root, "init", "-q")
    _git(root, "add", ".")
    _git(root, "-c", "user.email=t@t", "-c", "user.name=t", "commit", "-qm", "one")
    return root


def test_a_clean_checkout_is_its_head_and_a_changed_source_is_dirty(tmp_path):
    root = _repo(tmp_path)
    head = _git(root, "rev-parse", "HEAD")
    assert source_commit(root) == head and len(head) == 40
    (root / "notes.txt").write_text("changed, but not source\n")
    assert source_commit(root) == head
    (root / "roska" / "x.py").write_text("A = 2\n")
    assert source_commit(root) == head + DIRTY


def test_not_the_top_of_a_checkout_is_unknown(tmp_path):
    root = _repo(tmp_path)
    assert source_commit(root / "roska") == ""  # e.g. a wheel installed inside another repo
    assert source_commit(tmp_path / "plain") == ""


def test_this_checkout_names_its_own_head():
    here = source_commit()
    if here == "":
        pytest.skip("roska is not imported from a git checkout (an installed wheel)")
    checkout = Path(roska.__file__).resolve().parent.parent
    assert here.removesuffix(DIRTY) == _git(checkout, "rev-parse", "HEAD")
