"""The status codes of the compiled TR-BDF2 step (:func:`.stepkernel.trbdf2_step`): OK, the
step is taken; NONFINITE, taken and not finite; the others give the step back to the Python
path (a state near its limit, a crossing, a Newton failure, a singular iteration matrix)."""

OK, NEAR_LIMIT, CROSSED, NEWTON_FAILED, SINGULAR, NONFINITE = 0, 1, 2, 3, 4, 5
