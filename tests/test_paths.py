"""fahp.paths.write_result: atomic writes in full mode, a check against the committed file in quick mode."""

import os

import pytest

from fahp import paths


def test_full_mode_writes_the_text_and_leaves_no_temporary_file(tmp_path, monkeypatch):
    monkeypatch.setattr(paths, "QUICK", False)
    target = tmp_path / "results" / "t.csv"
    paths.write_result(target, "a,b\n1,2\n")
    assert target.read_text(encoding="utf-8") == "a,b\n1,2\n"
    paths.write_result(target, "a\n")  # replaces the whole file
    assert target.read_bytes() == b"a\n"
    assert os.listdir(target.parent) == ["t.csv"]


def test_quick_mode_checks_against_the_committed_file_and_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.setattr(paths, "QUICK", True)
    target = tmp_path / "t.csv"
    target.write_text("a,b\n1,2\n", encoding="utf-8")
    before = target.stat().st_mtime_ns
    paths.write_result(target, "a,b\n1,2\n")
    assert target.stat().st_mtime_ns == before and os.listdir(tmp_path) == ["t.csv"]
    with pytest.raises(AssertionError, match="t.csv differs"):
        paths.write_result(target, "a,b\n1,3\n")
    assert target.read_text(encoding="utf-8") == "a,b\n1,2\n"
    with pytest.raises(AssertionError, match="missing.csv differs"):
        paths.write_result(tmp_path / "missing.csv", "x\n")
    assert not (tmp_path / "missing.csv").exists()

