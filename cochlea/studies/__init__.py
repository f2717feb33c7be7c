"""Studies over many solutions: sweeps (any executor), tuning, the click, convergence, parallel
scaling.
"""

from . import click_response, convergence, parallel_scaling, sweeps, tuning

__all__ = ["click_response", "convergence", "parallel_scaling", "sweeps", "tuning"]
