"""The explorer page's own changes of its controls, told apart from the user's.

The page sets controls itself (the shape sliders follow the gait's phase, the harmonics reset, the loop's
points are redrawn), and each change reaches the control's Python callback as a user's would. A flag held
during the assignment does not tell them apart: while the document is held (``explorer_plots.held``),
Bokeh runs the callbacks only when it is released. So each value the page sets is remembered, and a
callback that sees that value is the page's echo.
"""

from __future__ import annotations


class Echoes:
    def __init__(self):
        self._values = {}  # (model id, attribute) -> the value the page set there

    def set(self, model, attr, value) -> None:
        """Set ``model.attr`` from the page (not the user): its callback will take it for an echo."""
        if getattr(model, attr) != value:
            self._values[(model.id, attr)] = value
            setattr(model, attr, value)

    def mine(self, model, attr, new) -> bool:
        """Whether a change of ``model.attr`` to ``new`` is one the page made (a different value: the user's,
        after the page's)."""
        key = (model.id, attr)
        return key in self._values and self._values.pop(key) == new
