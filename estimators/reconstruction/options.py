"""The reconstruction's choices, as plain constants (importing them costs nothing: the command line reads them)."""

#: The two methods: the paper's backstepping, and space marching along the characteristics.
METHODS = ("backstepping", "characteristics")
#: The smoothers of a record's estimate: none, the spectral Wiener smoother, or "auto" (the default).
SMOOTHERS = (None, "wiener", "auto")


def default_method(has_side_friction: bool) -> str:
    """The method a caller that names none gets: the characteristics for a well with side friction (the only
    one that carries the wall's friction, section 7.1), the paper's backstepping otherwise."""
    return "characteristics" if has_side_friction else "backstepping"


#: The default smoother: the Wiener smoother, or none when a low-pass cut-off is given (the command line's rule).
DEFAULT_SMOOTHER = "auto"
#: The stick-slip severity's default window (s) (:func:`estimators.metrics.stick_slip_severity`): longer than
#: the stick-slip cycles of the paper's well (19-24 s at 4 rad/s in the stick-slip scenario;
#: docs/decisions.md, "The stick-slip severity").
DEFAULT_SEVERITY_WINDOW = 30.0
