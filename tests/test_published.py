"""Published runs (results/published/<name>/, DESIGN.md): every file matches its manifest's
SHA-256 (their values are a record, not checked here), and publish/verify themselves."""
import json
from pathlib import Path

import pytest

from vqmdp.experiments import publish

ROOT = Path(__file__).resolve().parent.parent
FOLDERS = sorted(p.parent for p in (ROOT / "results" / "published").glob("*/manifest.json"))


@pytest.mark.parametrize("folder", FOLDERS, ids=[f.name for f in FOLDERS])
def test_published_files_match_their_manifest(folder):
    man = json.loads((folder / "manifest.json").read_text())
    assert man["files"] and man["commit"]
    assert publish.verify(folder) == []


def test_publish_writes_hashes_and_verify_finds_a_changed_file(tmp_path):
    results = tmp_path / "results"
    results.mkdir()
    (results / "a.csv").write_text("x\n1\n")
    (results / "b.png").write_bytes(b"\x89PNG fake")
    config = tmp_path / "c.yaml"
    config.write_text("scoring: {grid: between, vi8: {stop: 1}}\n")
    extra = tmp_path / "d.yaml"
    extra.write_text("scoring: {vi8: {stop: 0}}\n")
    man = publish.publish("run", results, ["a.csv", "b.png"], tmp_path / "pub",
                          configs=[config, extra], root=tmp_path)
    folder = tmp_path / "pub" / "run"
    assert set(man["files"]) == {"a.csv", "b.png"}
    assert man["files"]["a.csv"] == publish.sha256(results / "a.csv")
    assert man["config"] == {"scoring": {"grid": "between", "vi8": {"stop": 0}}}
    assert publish.verify(folder) == []
    (folder / "a.csv").write_text("x\n2\n")
    (folder / "stray.txt").write_text("?")
    assert publish.verify(folder) == ["a.csv", "stray.txt"]
    with pytest.raises(FileNotFoundError, match="missing.csv"):
        publish.publish("run", results, ["missing.csv"], tmp_path / "pub")
