"""Gaits: closed curves in shape space as Fourier series.

``r_j(t) = a0_j + sum_{k=1..K} a_jk cos(k t) + b_jk sin(k t)``, t in [0, 2 pi).
Derivatives are analytic. The JSON form is
``{"system": str, "order": K, "a0": [n], "a": [[K] * n], "b": [[K] * n]}``.

Bounds on gait files (larger ones are refused before any work, so no file
asks for unbounded time or memory): order K <= MAX_ORDER = 64 harmonics
(optimised gaits use 4 to 8; 64 resolves far more detail than the 24-step
integrators see), n <= MAX_SHAPE_VARIABLES = 200 shape variables, and at
most MAX_FILE_BYTES = 1 MB of UTF-8 JSON (a 200 x 64 gait needs ~0.6 MB).


Symmetry between shape variables (``SymmetryPair``, declared in the system
file): a follower copies its leader delayed by a fraction of the period and
with a sign, ``r_f(t) = sign * r_l(t - 2 pi shift)``. Cassie's right leg is
the left leg delayed by half a period, with hip abduction and hip rotation
mirrored (sign -1).
"""

from __future__ import annotations

import dataclasses as dc
import json
import math
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from ..errors import GaitError
from ..files.atomic_files import write_json_atomic
from ..files.input_files import MAX_SHAPE_VARIABLES, DuplicateKey, load_json, read_text_file
from .shape_system import ShapeSystem

GAIT_KEYS = ("system", "order", "a0", "a", "b")
MAX_ORDER = 64


def fourier_basis(t, order: int, derivative: int = 0) -> np.ndarray:
    """(T, 2K + 1): d^m/dt^m of [1, cos kt, sin kt] at the phases t (m = derivative)."""
    t = np.atleast_1d(np.asarray(t, float))
    k = np.arange(1, order + 1)
    kt = np.outer(t, k)
    # The m-th derivative of cos(kt) is k^m cos(kt + m pi/2), and of sin(kt) k^m sin(kt + m pi/2).
    shift = derivative * np.pi / 2
    km = k.astype(float) ** derivative
    const = np.full((len(t), 1), 1.0 if derivative == 0 else 0.0)
    return np.concatenate([const, np.cos(kt + shift) * km, np.sin(kt + shift) * km], axis=1)


def uniform_phases(M: int, endpoint: bool = False) -> np.ndarray:
    """M phases evenly spaced on [0, 2 pi), shape (M,); with ``endpoint`` also 2 pi, shape (M + 1,)."""
    return 2 * np.pi * np.arange(M + 1 if endpoint else M) / M


@dc.dataclass
class Gait:
    """A Fourier-series gait; a0 (n,), a and b (n, K)."""

    system: str
    a0: np.ndarray
    a: np.ndarray
    b: np.ndarray

    def __post_init__(self):
        self.a0 = np.asarray(self.a0, float).reshape(-1)
        n = len(self.a0)
        self.a = np.asarray(self.a, float).reshape(n, -1)
        self.b = np.asarray(self.b, float).reshape(n, -1)
        if self.a.shape != self.b.shape:
            raise GaitError(f"gait for {self.system!r}: a has shape {self.a.shape} but b has {self.b.shape}; both need n x order")
        for name, arr in (("a0", self.a0), ("a", self.a), ("b", self.b)):
            if not np.all(np.isfinite(arr)):
                raise GaitError(f"gait for {self.system!r}: {name} contains NaN or inf; give finite coefficients")

    @property
    def n(self) -> int:
        return len(self.a0)

    @property
    def order(self) -> int:
        return self.a.shape[1]

    # ---------------------------------------------------------- evaluation
    def coefficients(self) -> np.ndarray:
        """(n, 2K + 1): per variable [a0, a_1..a_K, b_1..b_K], so that r(t) = C @ fourier_basis(t)."""
        return np.concatenate([self.a0[:, None], self.a, self.b], axis=1)

    @classmethod
    def from_coefficients(cls, system: str, C) -> "Gait":
        C = np.asarray(C, float)
        K = (C.shape[1] - 1) // 2
        return cls(system, C[:, 0], C[:, 1:K + 1], C[:, K + 1:])

    def __call__(self, t, derivative: int = 0) -> np.ndarray:
        """r(t) or its derivative: t scalar -> (n,), t (M,) -> (M, n)."""
        out = fourier_basis(t, self.order, derivative) @ self.coefficients().T
        return out[0] if np.ndim(t) == 0 else out

    def sample(self, M: int):
        """M uniform times in [0, 2 pi) and r, r_dot there: (M,), (M, n), (M, n)."""
        t = uniform_phases(M)
        return t, self(t), self(t, 1)

    def centroid(self) -> np.ndarray:
        """Mean shape over the cycle: a0."""
        return self.a0.copy()

    def amplitude(self) -> float:
        """Root-mean-square distance from the centroid over the cycle."""
        return float(np.sqrt(0.5 * (np.sum(self.a**2) + np.sum(self.b**2))))

    # ------------------------------------------------------------ building
    @classmethod
    def circle(cls, system: str, n: int, plane=(0, 1), center=None, radius: float = 1.0, order: int = 4):
        """A counterclockwise circle in the (i, j) coordinate plane."""
        return cls.ellipse(system, n, plane, center, (radius, radius), 0.0, order)

    @classmethod
    def ellipse(cls, system: str, n: int, plane=(0, 1), center=None, radii=(1.0, 0.5), angle: float = 0.0, order: int = 4):
        """An ellipse in the (i, j) plane, semi-axes ``radii`` turned by ``angle``."""
        i, j = plane
        if not (0 <= i < n and 0 <= j < n and i != j):
            raise GaitError(f"plane {plane} needs two different shape indices in 0..{n - 1}")
        a0 = np.zeros(n) if center is None else np.asarray(center, float)
        a = np.zeros((n, max(order, 1)))
        b = np.zeros((n, max(order, 1)))
        ca, sa = math.cos(angle), math.sin(angle)
        ra, rb = radii
        # r_i = ra cos t ca - rb sin t sa, r_j = ra cos t sa + rb sin t ca
        a[i, 0], b[i, 0] = ra * ca, -rb * sa
        a[j, 0], b[j, 0] = ra * sa, rb * ca
        return cls(system, a0, a, b)

    @classmethod
    def fit(cls, system: str, points, order: int = 4):
        """Least-squares Fourier fit to M points sampled uniformly over one cycle."""
        points = np.asarray(points, float)
        M = len(points)
        if M < 2 * order + 1:
            raise GaitError(f"fitting order {order} needs at least {2 * order + 1} points, got {M}")
        if not np.all(np.isfinite(points)):
            raise GaitError("the points to fit contain NaN or inf; give finite shapes")
        steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
        closing = np.linalg.norm(points[0] - points[-1])
        if closing > 5.0 * max(np.median(steps), 1e-12):
            raise GaitError(f"the points do not form a closed cycle: the last point is {closing:.3g} from the first, "
                            f"{closing / max(np.median(steps), 1e-12):.0f} times the typical spacing; give one whole "
                            "period sampled uniformly (without repeating the first point)")
        t = uniform_phases(M)
        coef, *_ = np.linalg.lstsq(fourier_basis(t, order), points, rcond=None)
        return cls(system, coef[0], coef[1:order + 1].T, coef[order + 1:].T)

    def with_order(self, order: int) -> "Gait":
        """The same curve with K harmonics (truncated or zero-padded)."""
        a = np.zeros((self.n, order))
        b = np.zeros((self.n, order))
        k = min(order, self.order)
        a[:, :k], b[:, :k] = self.a[:, :k], self.b[:, :k]
        return Gait(self.system, self.a0, a, b)

    def embedded(self, system: str, n_new: int, index_map: Sequence[int], fill=None) -> "Gait":
        """Place this gait's variables at ``index_map`` of an n_new-dimensional gait.

        The other variables stay at ``fill`` (default 0), e.g. a 3-link
        swimmer's gait seeding a 6-link one.
        """
        a0 = np.zeros(n_new) if fill is None else np.asarray(fill, float).copy()
        a = np.zeros((n_new, self.order))
        b = np.zeros((n_new, self.order))
        for src, dst in enumerate(index_map):
            a0[dst], a[dst], b[dst] = self.a0[src], self.a[src], self.b[src]
        return Gait(system, a0, a, b)

    # ------------------------------------------------------------ JSON
    def to_dict(self) -> dict:
        return {"system": self.system, "order": self.order, "a0": self.a0.tolist(),
                "a": self.a.tolist(), "b": self.b.tolist()}

    def save(self, path) -> None:
        """Write JSON atomically (a temporary file renamed into place)."""
        write_json_atomic(path, self.to_dict())

    @classmethod
    def from_dict(cls, data: dict, source: str = "<gait>") -> "Gait":
        if not isinstance(data, dict):
            raise GaitError(f"{source}: a gait is a JSON object with keys {list(GAIT_KEYS)}")
        missing = [k for k in GAIT_KEYS if k not in data]
        extra = [k for k in data if k not in GAIT_KEYS]
        if missing or extra:
            raise GaitError(f"{source}: gait keys must be {list(GAIT_KEYS)}; missing {missing}, unknown {extra}")
        K = data["order"]
        if not isinstance(K, int) or isinstance(K, bool) or not 1 <= K <= MAX_ORDER:
            raise GaitError(f"{source}: 'order' must be a positive integer up to {MAX_ORDER}, got {_short(K)}")
        if not isinstance(data["system"], str):
            raise GaitError(f"{source}: 'system' must be a system name (text), got {_short(data['system'])}")
        a0 = _numbers(data["a0"], 1, "a0", source)
        n = a0.size
        if not 1 <= n <= MAX_SHAPE_VARIABLES:
            raise GaitError(f"{source}: 'a0' must hold one number per shape variable (1 to {MAX_SHAPE_VARIABLES}), got {n}")
        coef = {}
        for name in ("a", "b"):
            coef[name] = _numbers(data[name], 2, name, source)
            if coef[name].shape != (n, K):
                raise GaitError(f"{source}: {name!r} must be {n} lists of {K} numbers (n = len(a0), K = order), "
                                f"got shape {list(coef[name].shape)}")
        return cls(data["system"], a0, coef["a"], coef["b"])

    @classmethod
    def load(cls, path) -> "Gait":
        path = Path(path)
        text = read_text_file(path, "gait", GaitError)
        try:
            data = load_json(text)
        except DuplicateKey as e:
            raise GaitError(f"{path}: {e}") from None
        except json.JSONDecodeError as e:
            raise GaitError(f"{path}: not valid JSON ({e.msg} at line {e.lineno}, column {e.colno}); fix the file there") from None
        except RecursionError:
            raise GaitError(f"{path}: the JSON is nested too deeply; a gait is an object of lists of numbers") from None
        except ValueError:  # an integer of thousands of digits
            raise GaitError(f"{path}: a number has too many digits; give ordinary numbers") from None
        return cls.from_dict(data, str(path))


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _numbers(value, depth: int, name: str, source: str) -> np.ndarray:
    """A JSON list (depth 1) or list of lists (depth 2) of numbers as an array; GaitError naming ``name`` otherwise."""
    rows = value if depth == 2 else [value]
    ok = isinstance(value, list) and all(
        isinstance(row, list) and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in row) for row in rows)
    if not ok or len({len(row) for row in rows}) > 1:
        shape = "a list of numbers" if depth == 1 else "n lists of order numbers"
        raise GaitError(f"{source}: {name!r} must be {shape}; fix its value")
    try:
        return np.array(value, float)
    except OverflowError:  # an integer beyond the range of floats
        raise GaitError(f"{source}: {name!r} holds a number too large for a float; give finite coefficients") from None


@dc.dataclass(frozen=True)
class SymmetryPair:
    """follower(t) = sign * leader(t - 2 pi shift), for shape variables at these indices."""

    leader: int
    follower: int
    shift: float = 0.5
    sign: float = 1.0

    def harmonic_map(self, order: int) -> np.ndarray:
        """(K, 2, 2) per harmonic k: [a_f, b_f] = sign * R_k [a_l, b_l], a delay by 2 pi shift."""
        k = np.arange(1, order + 1)
        d = 2 * np.pi * self.shift * k
        c, s = np.cos(d), np.sin(d)
        # cos k(t - d) = cos kd cos kt + sin kd sin kt; sin k(t - d) = cos kd sin kt - sin kd cos kt
        return self.sign * np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], 1)


def symmetric(gait: Gait, pairs: Sequence[SymmetryPair]) -> Gait:
    """The gait whose follower variables copy their leaders as ``pairs`` say."""
    a0, a, b = gait.a0.copy(), gait.a.copy(), gait.b.copy()
    for p in pairs:
        R = p.harmonic_map(gait.order)
        a0[p.follower] = p.sign * gait.a0[p.leader]
        a[p.follower] = R[:, 0, 0] * gait.a[p.leader] + R[:, 0, 1] * gait.b[p.leader]
        b[p.follower] = R[:, 1, 0] * gait.a[p.leader] + R[:, 1, 1] * gait.b[p.leader]
    return Gait(gait.system, a0, a, b)


def check_gait_for(gait: Gait, system: ShapeSystem, source: str = "gait") -> None:
    """Raise GaitError unless the gait is made for ``system`` and fits its dimension."""
    if gait.system != system.name:
        raise GaitError(f"{source}: the gait is for system {gait.system!r}, not {system.name!r}; use a gait made for {system.name!r}")
    if gait.n != system.n:
        raise GaitError(f"{source}: the gait has {gait.n} shape variables but {system.name!r} has {system.n} ({', '.join(system.shape_names)})")


def area_matrix(gait: Gait) -> np.ndarray:
    """Signed areas S_ij = (1/2) closed integral of (r_i dr_j - r_j dr_i), shape (n, n)."""
    k = np.arange(1, gait.order + 1)
    return np.pi * (np.einsum("ik,jk,k->ij", gait.a, gait.b, k) - np.einsum("jk,ik,k->ij", gait.a, gait.b, k))


def degenerate_reason(gait: Gait, tol: float = 1e-9) -> Optional[str]:
    """Why a gait encloses no area (a point, or a path that retraces itself), or None."""
    amp2 = gait.amplitude() ** 2
    if amp2 < tol**2:
        return "it is a single point (all harmonics zero)"
    if np.max(np.abs(area_matrix(gait))) < tol * amp2:
        return "it retraces its own path (e.g. back and forth along a segment) and encloses no area"
    return None
