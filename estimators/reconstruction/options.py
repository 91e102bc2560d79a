"""The reconstruction's choices, as plain constants (importing them costs nothing: the command line reads them)."""

#: The two methods: the paper's backstepping, and space marching along the characteristics.
METHODS = ("backstepping", "characteristics")
#: The smoothers of a record's estimate: none, the spectral Wiener smoother, or "auto" (the default).
SMOOTHERS = (None, "wiener", "auto")
#: The default smoother: the Wiener smoother, or none when a low-pass cut-off is given (the command line's rule).
DEFAULT_SMOOTHER = "auto"
