"""What the geometry of shape space needs of a system: a local connection over named shape variables.

Geometry knows no plant. A mechanics.locomotion_system.LocomotionSystem is
a ShapeSystem; so is anything else with these members (a structural type:
nothing to inherit).
"""

from __future__ import annotations

from typing import Any, Callable, List, Protocol, Tuple

import numpy as np


class ShapeSystem(Protocol):
    """A system whose body velocity is ``xi = -A(r) r_dot`` over n shape variables.

    ``evaluate`` returns at shape points (P, n) an object with ``A`` (P, d, n),
    ``dA`` (P, d, n, n) or None, ``metric`` (P, n, n) and ``dmetric``
    (P, n, n, n) or None; ``connection_and_pullback`` A and a function taking a
    cotangent (P, d, n), or a batch of them (o, P, d, n), to its gradient in r
    (P, n), or (o, P, n).
    """

    @property
    def name(self) -> str:
        """The system's name (gaits name the system they are for)."""

    @property
    def n(self) -> int:
        """The number of shape variables."""

    @property
    def shape_names(self) -> List[str]:
        """The shape variables' names."""

    @property
    def group(self) -> Any:
        """The position group: lie_groups.SE2 or lie_groups.SO3."""

    @property
    def group_name(self) -> str:
        """SE2 or SO3."""

    @property
    def cost_metric(self) -> str:
        """power, inertia or euclidean."""

    def evaluate(self, r, derivatives: bool = True, check_limits: bool = True) -> Any: ...

    def check_shape(self, r, check_limits: bool = True) -> np.ndarray: ...

    def check_cost_metric(self, shapes, data) -> None: ...

    def connection_and_pullback(self, r, check_limits: bool = True) -> Tuple[np.ndarray, Callable]: ...
