"""Status codes the step kernels return, and the layouts of the arrays they fill."""

OK = 0
NON_FINITE = 1
NEGATIVE_DENSITY = 2
NEGATIVE_PRESSURE = 3
NEGATIVE_DEPTH = 4
DT_COLLAPSED = 5      # march: an adaptive dt below the collapse threshold
TOO_MANY_STEPS = 6    # march: the current dt would need more steps than allowed
BAD_SHAPE = 9

REASONS = {
    NON_FINITE: "non-finite state",
    NEGATIVE_DENSITY: "negative density",
    NEGATIVE_PRESSURE: "negative pressure",
    NEGATIVE_DEPTH: "negative depth",
    BAD_SHAPE: "work arrays of the wrong shape",
}

# layout of the per-step output array ``out`` of every step kernel
OUT_SPEED = 0      # largest wave speed of the new state (for the next dt)
OUT_DEMOTED = 1    # cells reconstructed piecewise constant this step (positivity fallback)
OUT_BAD_CELL = 2   # interior index of the first inadmissible cell, -1 if none
OUT_TOTALS = 3     # sum_i U_i dx of each conserved row, m entries from here, then the total
                   # source sum_k s_k of each row a source term changes (over a sloping bottom)

# layout of the time-loop state ``clock`` that :func:`.stepper.march` reads and advances
CLOCK_T = 0        # time reached
CLOCK_T_END = 1    # time to reach
CLOCK_DT_FIXED = 2  # fixed time step, 0 = adaptive
CLOCK_CFL = 3      # Courant number of the adaptive step
CLOCK_SPEED = 4    # largest wave speed of the current state
CLOCK_DT = 5       # the last time step tried (the failing one after a failure)
CLOCK_CFL_MAX = 6  # largest dt * speed / dx taken
CLOCK_STEPS = 7    # steps taken
CLOCK_DEMOTED = 8  # sum over steps of the cells the positivity fallback made first order
CLOCK_SIZE = 9
