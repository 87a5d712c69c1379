"""The example plugin's own test, as a solver author writes it in their repository:
pmbench_check runs the solver on standard cases and fails on a miss."""

from pathlib import Path

PLUGIN = str(Path(__file__).with_name("rusanov_plugin.py"))


def test_rusanov_converges_like_a_monotone_scheme(pmbench_check):
    # A monotone scheme converges in L1 at least like h^(1/2) for data of bounded variation
    # (Kuznetsov 1976), and like h on smooth solutions (first order, with a margin of 0.1).
    pmbench_check("rusanov-example", cases=["burgers-shock", "burgers-rarefaction"], plugins=[PLUGIN], order={"u": 0.5})
    pmbench_check("rusanov-example", cases=["burgers-sine-smooth"], plugins=[PLUGIN], order={"u": 0.9})
