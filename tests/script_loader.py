"""Load a script of the repository (a benchmark or an example, not a package module) as a
module, so a test can call its functions."""

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parent.parent


def load_script(relative_path: str) -> ModuleType:
    """``benchmarks/NAME.py`` or ``examples/NAME.py`` imported as module ``NAME``; it is
    registered in ``sys.modules`` first, as its dataclasses look their module up there."""
    path = ROOT / relative_path
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module
