"""Water: shorelines of a target dimension (eq. (12)-(13)), carved beds and banks, ripples (eq. (11))."""

__all__: list[str] = []   # modules: stage, shoreline, ripple
