"""Matrix Lie groups of position spaces: SE(2) and SO(3).

Group elements are 3x3 matrices: homogeneous transforms for SE(2) and
rotation matrices for SO(3). Lie algebra elements are coordinate vectors of
shape (..., 3): ``(v_x, v_y, omega)`` for se(2) and the angular velocity
``(w_x, w_y, w_z)`` for so(3). Every function accepts leading batch axes.

Conventions (see the package docstring):
- ``hat``/``vee`` map between coordinates and matrices, ``exp``/``log`` between
  the algebra and the group;
- ``Ad(g)`` acts on algebra coordinates as ``vee(g hat(x) g^-1)``;
- ``ad(x) y = bracket(x, y) = vee(hat(x) hat(y) - hat(y) hat(x))``;
- ``dexp(x)`` is the left-trivialised derivative of exp:
  ``exp(x)^-1 d exp(x) = hat(dexp(x) dx)``, i.e. the series
  ``sum_k (-1)^k ad(x)^k / (k+1)!``.
- ``to_coords`` gives the position coordinates this project reports:
  ``(x, y, theta)`` for SE(2) and the rotation vector for SO(3).
"""

from __future__ import annotations

import numpy as np

# Below this angle the closed forms switch to their Taylor series; the series
# are accurate to machine precision there (the next term is ~ angle^4 / 5040).
_SMALL_ANGLE = 1e-4


def _sinc(t):
    """sin(t)/t, accurate near 0."""
    t = np.asarray(t, dtype=float)
    small = np.abs(t) < _SMALL_ANGLE
    safe = np.where(small, 1.0, t)
    return np.where(small, 1.0 - t**2 / 6.0, np.sin(safe) / safe)


def _cosc(t):
    """(1 - cos t)/t, accurate near 0."""
    t = np.asarray(t, dtype=float)
    small = np.abs(t) < _SMALL_ANGLE
    safe = np.where(small, 1.0, t)
    return np.where(small, t / 2.0 - t**3 / 24.0, (1.0 - np.cos(safe)) / safe)


def _c2(t):
    """(1 - cos t)/t^2, accurate near 0."""
    t = np.asarray(t, dtype=float)
    small = np.abs(t) < _SMALL_ANGLE
    safe = np.where(small, 1.0, t)
    return np.where(small, 0.5 - t**2 / 24.0, (1.0 - np.cos(safe)) / safe**2)


def _c3(t):
    """(t - sin t)/t^3, accurate near 0."""
    t = np.asarray(t, dtype=float)
    small = np.abs(t) < _SMALL_ANGLE
    safe = np.where(small, 1.0, t)
    return np.where(small, 1.0 / 6.0 - t**2 / 120.0, (safe - np.sin(safe)) / safe**3)


class SE2:
    """The planar rigid motions, coordinates (x, y, theta)."""

    name = "SE2"
    dim = 3

    @staticmethod
    def hat(xi):
        xi = np.asarray(xi, dtype=float)
        out = np.zeros(xi.shape[:-1] + (3, 3))
        out[..., 0, 1] = -xi[..., 2]
        out[..., 1, 0] = xi[..., 2]
        out[..., 0, 2] = xi[..., 0]
        out[..., 1, 2] = xi[..., 1]
        return out

    @staticmethod
    def vee(m):
        m = np.asarray(m, dtype=float)
        return np.stack([m[..., 0, 2], m[..., 1, 2], m[..., 1, 0]], axis=-1)

    @staticmethod
    def from_coords(c):
        """Homogeneous matrix of the pose (x, y, theta)."""
        c = np.asarray(c, dtype=float)
        ct, st = np.cos(c[..., 2]), np.sin(c[..., 2])
        out = np.zeros(c.shape[:-1] + (3, 3))
        out[..., 0, 0] = ct
        out[..., 0, 1] = -st
        out[..., 1, 0] = st
        out[..., 1, 1] = ct
        out[..., 0, 2] = c[..., 0]
        out[..., 1, 2] = c[..., 1]
        out[..., 2, 2] = 1.0
        return out

    @staticmethod
    def to_coords(g):
        """(x, y, theta) of a homogeneous matrix, theta in (-pi, pi]."""
        g = np.asarray(g, dtype=float)
        theta = np.arctan2(g[..., 1, 0], g[..., 0, 0])
        return np.stack([g[..., 0, 2], g[..., 1, 2], theta], axis=-1)

    @staticmethod
    def exp(xi):
        xi = np.asarray(xi, dtype=float)
        w = xi[..., 2]
        a, b = _sinc(w), _cosc(w)
        x = a * xi[..., 0] - b * xi[..., 1]
        y = b * xi[..., 0] + a * xi[..., 1]
        return SE2.from_coords(np.stack([x, y, w], axis=-1))

    @staticmethod
    def log(g):
        c = SE2.to_coords(g)
        w = c[..., 2]
        a, b = _sinc(w), _cosc(w)
        det = a * a + b * b
        vx = (a * c[..., 0] + b * c[..., 1]) / det
        vy = (-b * c[..., 0] + a * c[..., 1]) / det
        return np.stack([vx, vy, w], axis=-1)

    @staticmethod
    def inverse(g):
        g = np.asarray(g, dtype=float)
        out = np.zeros_like(g)
        rt = np.swapaxes(g[..., :2, :2], -1, -2)
        out[..., :2, :2] = rt
        out[..., :2, 2] = -np.einsum("...ij,...j->...i", rt, g[..., :2, 2])
        out[..., 2, 2] = 1.0
        return out

    @staticmethod
    def Ad(g):
        g = np.asarray(g, dtype=float)
        out = np.zeros(g.shape[:-2] + (3, 3))
        out[..., :2, :2] = g[..., :2, :2]
        out[..., 0, 2] = g[..., 1, 2]
        out[..., 1, 2] = -g[..., 0, 2]
        out[..., 2, 2] = 1.0
        return out

    @staticmethod
    def ad(xi):
        xi = np.asarray(xi, dtype=float)
        out = np.zeros(xi.shape[:-1] + (3, 3))
        out[..., 0, 1] = -xi[..., 2]
        out[..., 1, 0] = xi[..., 2]
        out[..., 0, 2] = xi[..., 1]
        out[..., 1, 2] = -xi[..., 0]
        return out

    @staticmethod
    def bracket(a, b):
        return np.einsum("...ij,...j->...i", SE2.ad(a), np.asarray(b, dtype=float))

    @staticmethod
    def dexp(xi):
        """Left-trivialised derivative of exp, shape (..., 3, 3)."""
        xi = np.asarray(xi, dtype=float)
        w = xi[..., 2]
        # ad(xi) = [[w J, u], [0, 0]] with J the quarter turn and u = (vy, -vx),
        # so the series splits into phi1(-w J) on the rotation block and
        # -phi2(-w J) u in the last column, phi1(X) = sum X^k/(k+1)!,
        # phi2(X) = sum X^k/(k+2)!; both have closed forms for X = theta J.
        a, b = _sinc(w), _cosc(w)
        c2, c3 = _c2(w), _c3(w)
        ux, uy = xi[..., 1], -xi[..., 0]
        out = np.zeros(xi.shape[:-1] + (3, 3))
        out[..., 0, 0] = a
        out[..., 0, 1] = b
        out[..., 1, 0] = -b
        out[..., 1, 1] = a
        out[..., 0, 2] = -(c2 * ux + c3 * w * uy)
        out[..., 1, 2] = -(c2 * uy - c3 * w * ux)
        out[..., 2, 2] = 1.0
        return out


class SO3:
    """The spatial rotations, coordinates the rotation vector."""

    name = "SO3"
    dim = 3

    @staticmethod
    def hat(w):
        w = np.asarray(w, dtype=float)
        out = np.zeros(w.shape[:-1] + (3, 3))
        out[..., 0, 1] = -w[..., 2]
        out[..., 0, 2] = w[..., 1]
        out[..., 1, 0] = w[..., 2]
        out[..., 1, 2] = -w[..., 0]
        out[..., 2, 0] = -w[..., 1]
        out[..., 2, 1] = w[..., 0]
        return out

    @staticmethod
    def vee(m):
        m = np.asarray(m, dtype=float)
        return np.stack([m[..., 2, 1], m[..., 0, 2], m[..., 1, 0]], axis=-1)

    @staticmethod
    def exp(w):
        w = np.asarray(w, dtype=float)
        t = np.linalg.norm(w, axis=-1)
        k = SO3.hat(w)
        eye = np.broadcast_to(np.eye(3), k.shape)
        return eye + _sinc(t)[..., None, None] * k + _c2(t)[..., None, None] * (k @ k)

    @staticmethod
    def log(R):
        R = np.asarray(R, dtype=float)
        tr = np.trace(R, axis1=-2, axis2=-1)
        cos_t = np.clip((tr - 1.0) / 2.0, -1.0, 1.0)
        t = np.arccos(cos_t)
        axis_part = SO3.vee(R - np.swapaxes(R, -1, -2)) / 2.0  # = sin(t) * axis
        out = axis_part / _sinc(t)[..., None]
        # Near t = pi, sin(t) loses the axis; recover it from R + I instead.
        near_pi = t > np.pi - 1e-3
        if np.any(near_pi):
            Rb = np.broadcast_to(R, t.shape + (3, 3))[near_pi]
            tb = t[near_pi]
            B = ((Rb + np.swapaxes(Rb, -1, -2)) / 2.0 + np.eye(3)) / 2.0
            col = np.argmax(np.diagonal(B, axis1=-2, axis2=-1), axis=-1)
            ax = B[np.arange(len(col)), :, col]
            ax /= np.linalg.norm(ax, axis=-1, keepdims=True)
            sign = np.sign(np.einsum("...i,...i->...", ax, axis_part[near_pi]))
            sign = np.where(sign == 0, 1.0, sign)
            out = np.array(out, copy=True)
            out[near_pi] = ax * (sign * tb)[..., None]
        return out

    @staticmethod
    def from_coords(c):
        return SO3.exp(c)

    @staticmethod
    def to_coords(R):
        return SO3.log(R)

    @staticmethod
    def inverse(R):
        return np.swapaxes(np.asarray(R, dtype=float), -1, -2)

    @staticmethod
    def Ad(R):
        return np.asarray(R, dtype=float)

    @staticmethod
    def ad(w):
        return SO3.hat(w)

    @staticmethod
    def bracket(a, b):
        a, b = np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
        return np.cross(a, b)

    @staticmethod
    def dexp(w):
        """Left-trivialised derivative of exp, shape (..., 3, 3)."""
        w = np.asarray(w, dtype=float)
        t = np.linalg.norm(w, axis=-1)
        k = SO3.hat(w)
        eye = np.broadcast_to(np.eye(3), k.shape)
        return eye - _c2(t)[..., None, None] * k + _c3(t)[..., None, None] * (k @ k)


def _dc2_over_t(t):
    """c2'(t) / t for c2 = (1 - cos t)/t^2, accurate near 0."""
    t = np.asarray(t, dtype=float)
    small = np.abs(t) < 1e-2
    safe = np.where(small, 1.0, t)
    exact = (safe * np.sin(safe) - 2.0 * (1.0 - np.cos(safe))) / safe**4
    return np.where(small, -1.0 / 12.0 + t**2 / 180.0 - t**4 / 6720.0, exact)


def _dc3_over_t(t):
    """c3'(t) / t for c3 = (t - sin t)/t^3, accurate near 0."""
    t = np.asarray(t, dtype=float)
    small = np.abs(t) < 1e-2
    safe = np.where(small, 1.0, t)
    exact = (safe * (1.0 - np.cos(safe)) - 3.0 * (safe - np.sin(safe))) / safe**5
    return np.where(small, -1.0 / 60.0 + t**2 / 1260.0 - t**4 / 60480.0, exact)


def so3_dexp_directional(w, delta):
    """d/de dexp(w + e delta) at e = 0, shapes (..., 3) -> (..., 3, 3)."""
    w = np.asarray(w, dtype=float)
    delta = np.asarray(delta, dtype=float)
    t = np.linalg.norm(w, axis=-1)
    k, dk = SO3.hat(w), SO3.hat(delta)
    wd = np.einsum("...i,...i->...", w, delta)[..., None, None]
    return (-_dc2_over_t(t)[..., None, None] * wd * k - _c2(t)[..., None, None] * dk
            + _dc3_over_t(t)[..., None, None] * wd * (k @ k) + _c3(t)[..., None, None] * (dk @ k + k @ dk))


def nearest_branch(group, coords, near):
    """The coordinates of the same element as ``coords`` on the branch nearest ``near``.

    A net displacement has many coordinates: theta + 2 pi k on SE(2), the
    rotation vector (t + 2 pi k) u on SO(3). A body's net turn over a cycle
    is the integral of its angular velocity, which never wraps; ``near`` (an
    estimate of it, e.g. the path followed continuously) picks that branch.
    Shapes (..., 3).
    """
    coords = np.array(coords, dtype=float)
    near = np.asarray(near, dtype=float)
    if group is SE2:
        coords[..., 2] += 2 * np.pi * np.round((near[..., 2] - coords[..., 2]) / (2 * np.pi))
        return coords
    t = np.linalg.norm(coords, axis=-1, keepdims=True)
    u = np.where(t > 1e-12, coords / np.maximum(t, 1e-300), near / np.maximum(np.linalg.norm(near, axis=-1,
                                                                                               keepdims=True), 1e-300))
    # Candidates (t + 2 pi k) u; the projection of near on u picks k.
    along = np.einsum("...i,...i->...", near, u)[..., None]
    k = np.round((along - t) / (2 * np.pi))
    return (t + 2 * np.pi * k) * u


def continuous_coords(group, path) -> np.ndarray:
    """Coordinates along a path of group elements from the identity, followed without wrapping, (P, 3).

    Each element's coordinates are taken on the branch nearest the previous
    one's: theta keeps counting past pi, and a rotation vector keeps its
    direction through a half turn. The steps must be small (well under pi).
    """
    path = np.asarray(path, dtype=float)
    raw = group.to_coords(path)
    out = np.empty_like(raw)
    previous = np.zeros(3)
    for i, c in enumerate(raw):
        previous = out[i] = nearest_branch(group, c, previous)
    return out


GROUPS = {"SE2": SE2, "SO3": SO3}


def group_by_name(name: str):
    """The group class for ``"SE2"`` or ``"SO3"``."""
    try:
        return GROUPS[name]
    except KeyError:
        raise ValueError(
            f"unknown position group {name!r}; use one of {sorted(GROUPS)}"
        ) from None
