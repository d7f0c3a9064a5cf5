"""The status codes of the compiled TR-BDF2 step (:func:`.stepkernel.trbdf2_step`): OK, the
step is taken; NONFINITE, taken and not finite; the others give the step back to the Python
path (a state near its limit, a crossing, a Newton failure, a singular iteration matrix)."""

OK, NEAR_LIMIT, CROSSED, NEWTON_FAILED, SINGULAR, NONFINITE = 0, 1, 2, 3, 4, 5
#: not a status: the index of ``CompiledStepper.codes`` that counts the steps taken with the
#: limits frozen by ``System.freeze_limits`` (a state near its limit)
FROZEN = 6
