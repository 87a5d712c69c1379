"""Running solvers: one timed run and its failures (:mod:`.timed`), from a
Result to a stored row and profile (:mod:`.rows`), the task plan with its
parameters resolved once (:mod:`.plan`), the code a worker runs
(:mod:`.worker`), the local worker pool (:mod:`.pool`), the matrix over the
pool or an Executor (:mod:`.matrix`), and runs in this process (:mod:`.direct`)."""

from .direct import convergence, solve
from .matrix import run_matrix
from .plan import DEFAULT_TIMEOUT, Task, case_parameters, make_task, plan
from .rows import profile_of, result_row
from .timed import execute, failed

__all__ = ["DEFAULT_TIMEOUT", "Task", "case_parameters", "convergence", "execute", "failed", "make_task", "plan",
           "profile_of", "result_row", "run_matrix", "solve"]
