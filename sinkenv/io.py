"""Atomic writes: a result file is either the old one or the complete new one, never half."""

from __future__ import annotations

import json
import os
import tempfile
from contextlib import contextmanager
from functools import lru_cache
from pathlib import Path


def git_commit() -> str | None:
    """The checkout's commit (provenance of a fitted number), or None outside a git checkout."""
    import subprocess

    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                              cwd=Path(__file__).parent, check=True).stdout.strip()
    except Exception:  # noqa: BLE001  (no git, not a checkout: no provenance, not an error)
        return None


def provenance() -> dict:
    """Where a stochastic figure was computed: the DEM's histories depend on the CPU target
    numba compiled for, the thread count (not the results: the kernels are bit-identical
    across threads) and the package versions, so results record them."""
    import os
    import platform

    import numba
    import numpy

    cpu = platform.processor() or ""
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next((ln.split(":", 1)[1].strip() for ln in fh if ln.startswith("model name")), cpu)
    except OSError:
        pass
    return {"commit": git_commit(), "cpu": cpu, "machine": platform.machine(),
            "numba_cpu_name": os.environ.get("NUMBA_CPU_NAME", "host"),
            "numba_cpu_features": os.environ.get("NUMBA_CPU_FEATURES"),
            "numba_threads": numba.get_num_threads(), "numba": numba.__version__,
            "numpy": numpy.__version__, "python": platform.python_version()}


def write_bytes_atomic(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to a temporary file beside ``path``, fsync, then rename over ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def write_json_atomic(path: str | Path, obj) -> Path:
    """JSON (indented, UTF-8) written atomically."""
    return write_bytes_atomic(path, (json.dumps(obj, indent=2) + "\n").encode())


@contextmanager
def file_lock(lock_path: str | Path):
    """An exclusive lock held on ``lock_path`` (created if missing) for the ``with`` block:
    processes that take the same lock run the block one at a time."""
    import fcntl

    lock_path = Path(lock_path)
    lock_path.parent.mkdir(parents=True, exist_ok=True)
    with open(lock_path, "w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def update_json_locked(path: str | Path, update) -> dict:
    """Read-modify-write a JSON file under an exclusive lock (``path`` + ``.lock``), written
    atomically: ``update(obj)`` changes the object read from disk (``{}`` if none) in place.
    Two processes adding their own entries to one results file then never lose each other's.
    Returns the object written."""
    path = Path(path)
    with file_lock(path.with_name(path.name + ".lock")):
        obj = json.loads(path.read_text()) if path.is_file() else {}
        update(obj)
        write_json_atomic(path, obj)
    return obj


#: what cannot change a DEM bench result, left out of the ``"dem"`` scope of
#: :func:`code_version`: the cheap models and their fits, the environment and the policy,
#: plotting, rendering, the command line, and the campaign's own table machinery. Work on
#: them leaves a DEM campaign's table open for more rows; anything else (the DEM, the
#: coupling, the beds, the bench protocol, the gripper model, the soils, their calibrations)
#: closes it.
NOT_DEM_RESULTS = ("envs/", "terramechanics/", "backends.py", "chart.py", "cli.py",
                   "__main__.py", "plots.py", "render.py", "progress.py", "validation.py",
                   "fitting.py", "sweep.py", "campaign_table.py", "distilled.py",
                   "bench/cheap_models.py", "fast_backends.json", "distilled_model.json",
                   "ppo_gripper_sinkage_vecnormalize.json", "ensemble_scatter.json")

CODE_SCOPES = ("all", "dem")


def code_version(scope: str = "all") -> str:
    """A hash of everything in the installed package that can change a result: every Python
    source of ``sinkenv``, the MJCF model and the fitted models (``models/*.json``). With
    ``scope="dem"``, only what can change a DEM bench result (everything but
    :data:`NOT_DEM_RESULTS`). Results tables record it; a table never mixes rows of two
    versions (:mod:`sinkenv.sweep`)."""
    return _code_version(scope)  # hashed_files refuses an unknown scope


#: the data packages installed as sinkenv.mjcf and sinkenv.models (their folders in a wheel)
DATA_PACKAGES = ("mjcf", "models")


def hashed_files(scope: str = "all") -> list[Path]:
    """The files :func:`code_version` hashes in ``scope``, in the order it hashes them."""
    from importlib import resources

    if scope not in CODE_SCOPES:
        raise ValueError(f"scope must be one of {CODE_SCOPES}, got {scope!r}")

    def wanted(rel: str) -> bool:
        return scope == "all" or not any(rel == x or rel.startswith(x) or rel.endswith("/" + x)
                                         for x in NOT_DEM_RESULTS)

    root = Path(__file__).resolve().parent
    # the sources; a wheel also installs the data packages mjcf/ and models/ inside the
    # package (an editable install leaves them beside it): their files are hashed below, by
    # name, and their package markers not at all, so both layouts give one version
    out = [p for p in sorted(root.rglob("*.py"))
           if "__pycache__" not in p.parts and p.relative_to(root).parts[0] not in DATA_PACKAGES
           and wanted(p.relative_to(root).as_posix())]
    for pkg, pattern in (("sinkenv.mjcf", "*.xml"), ("sinkenv.models", "*.json")):
        try:
            folder = Path(str(resources.files(pkg)))
        except ModuleNotFoundError:
            folder = root.parent / ("mjcf" if pkg.endswith("mjcf") else "models")
        out += [p for p in sorted(folder.glob(pattern)) if wanted(p.name)]
    return out


@lru_cache(maxsize=None)
def _code_version(scope: str) -> str:
    import hashlib

    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for p in hashed_files(scope):
        # the name a file has whatever the install's layout: a source by its path in the
        # package, a data file as mjcf/NAME or models/NAME (an editable install finds those
        # beside the package, a wheel inside it; both must give one version)
        if p.suffix == ".py":
            name = p.relative_to(root).as_posix()
        else:
            name = f"{'mjcf' if p.suffix == '.xml' else 'models'}/{p.name}"
        h.update(name.encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]
