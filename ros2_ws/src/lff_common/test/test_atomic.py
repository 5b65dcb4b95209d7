"""Whole-or-nothing files: their permissions, and the temporaries a killed write leaves."""
import os
import stat

import pytest

from lff_common.atomic import atomic_write, remove_stale_temporaries


def test_a_file_gets_the_umask_s_permissions_like_any_other(tmp_path):
    old = os.umask(0o022)
    try:
        with atomic_write(tmp_path / "session.json") as handle:
            handle.write("{}")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "session.json").stat().st_mode) == 0o644


def test_a_write_that_fails_leaves_the_old_file(tmp_path):
    path = tmp_path / "model.npz"
    path.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_write(path) as handle:
            handle.write("half")
            raise RuntimeError("killed")
    assert path.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == \
        ["model.npz"]


def test_the_temporaries_of_killed_writes_are_removed_and_nothing_else(tmp_path):
    stale = tmp_path / ".model_000003.npz.k2x_9ab0.tmp"
    stale.write_bytes(b"half a model")
    keep = [tmp_path / "model_000002.npz", tmp_path / ".hidden", tmp_path / "notes.tmp"]
    for path in keep:
        path.write_bytes(b"x")
    assert remove_stale_temporaries(tmp_path) == [stale]
    assert all(p.exists() for p in keep) and not stale.exists()
    assert remove_stale_temporaries(tmp_path / "missing") == []
