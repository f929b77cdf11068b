"""Project hygiene: the README's commands are the ones CI runs; the reference data is intact."""

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _readme_commands():
    text = (ROOT / "README.md").read_text()
    quick = text.split("## Quick start", 1)[1].split("\n## ", 1)[0]
    blocks = [b.split("\n", 1)[1].strip() for b in quick.split("```bash")[1:]]
    return [b.split("```")[0].strip() for b in blocks]


def test_readme_starts_with_two_commands_and_ci_runs_the_test_one():
    main_cmd, test_cmd = _readme_commands()
    assert "sinkenv bench" in main_cmd and "pytest" in test_cmd
    ci = (ROOT / ".ci" / "run").read_text()
    assert test_cmd in ci.splitlines()


def test_packaged_reference_matches_shared_reference():
    shared = ROOT.parent / "shared" / "reference"
    if not shared.is_dir():
        pytest.skip("no ../shared/reference beside this checkout")
    for f in shared.glob("*.csv"):
        assert (ROOT / "sinkenv" / "data" / f.name).read_text() == f.read_text(), f.name


def test_every_subpackage_is_installed():
    import tomllib

    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "sinkenv").rglob("__init__.py")}
    assert found <= listed, f"not installed by pip: {sorted(found - listed)}"


def test_a_wheels_layout_hashes_the_same_sources_as_an_editable_install(tmp_path, monkeypatch):
    """A wheel installs mjcf/ and models/ inside the package, with their package markers: the
    sources hashed must be the same files either way (CI's `pip install .` against a
    checkout's campaign)."""
    import shutil

    import sinkenv.io as sio

    root = Path(sio.__file__).resolve().parent
    ignore = shutil.ignore_patterns("__pycache__")
    wheel = tmp_path / "site" / "sinkenv"
    shutil.copytree(root, wheel, ignore=ignore)
    for data in sio.DATA_PACKAGES:
        if (root.parent / data).is_dir():  # an editable checkout: lay it out as a wheel does
            shutil.copytree(root.parent / data, wheel / data, ignore=ignore)
    assert (wheel / "mjcf" / "__init__.py").is_file()

    def sources(folder):
        return sorted(p.relative_to(folder).as_posix() for p in sio.hashed_files("dem")
                      if p.suffix == ".py")

    mine = sources(root)
    monkeypatch.setattr(sio, "__file__", str(wheel / "io.py"))
    assert sources(wheel) == mine


def test_the_code_version_does_not_depend_on_where_the_data_files_lie(tmp_path, monkeypatch):
    """An editable install finds mjcf/ and models/ beside the package, a wheel inside it: the
    same files must give the same version."""
    import sinkenv.io as sio

    package = tmp_path / "site" / "sinkenv"          # the installed package's folder
    src = package / "io.py"
    beside = tmp_path / "repo" / "mjcf" / "gripper.xml"
    inside = package / "mjcf" / "gripper.xml"
    for p in (beside, inside):
        p.parent.mkdir(parents=True)
        p.write_text("<mujoco/>")
    src.write_text("# a source")
    monkeypatch.setattr(sio, "__file__", str(src))
    versions = []
    for data in (beside, inside):
        monkeypatch.setattr(sio, "hashed_files", lambda scope="all", d=data: [src, d])
        sio._code_version.cache_clear()
        versions.append(sio._code_version("all"))
    sio._code_version.cache_clear()
    assert versions[0] == versions[1]
