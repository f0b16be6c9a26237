"""Shared fixtures and named tolerances of the test suite."""

import functools
import os
import sys
from pathlib import Path

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")
# The build tool of the generated models (models/build_models.py) and its robot builders
# (models/builders/) are not part of the package: the tests import them from the models folder.
MODELS = Path(__file__).resolve().parents[1] / "models"
if str(MODELS) not in sys.path:
    sys.path.insert(0, str(MODELS))

# Round-off of closed-form algebra on 3x3 and 6x6 matrices.
ALGEBRA_TOL = 1e-12
# Central differences with step h = 1e-6 are accurate to ~h^2 times the
# third derivative, far below this; the floor is round-off (~eps / h).
FD_STEP = 1e-6
FD_TOL = 1e-6


@pytest.fixture(scope="session", autouse=True)
def one_blas_thread():
    """The suite's linear algebra on one BLAS thread, as the command line runs it."""
    from drake_geomp.blas_threads import single_threaded_blas

    with single_threaded_blas():
        yield


@pytest.fixture(scope="session")
def systems():
    """Loaded systems, built once per session (plants are costly)."""
    from drake_geomp.mechanics import cached_system

    return cached_system


@pytest.fixture(scope="module")
def shipped_systems_loaded_once():
    """The command line's load_system, memoised for shipped names (plants are costly)."""
    from drake_geomp.mechanics import systems

    load = systems.load_system
    cached = functools.lru_cache(maxsize=None)(load)
    names = set(systems.shipped_system_names())
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(systems, "load_system", lambda name: cached(name) if name in names else load(name))
        yield
