"""This paper's edition: its readings, the study of its figures, its quantities and claims, the
predictions of its Sec. V, the figures and their plotting.
"""

from . import claims, figures, plotting, predictions, quantities, readings, study

__all__ = ["claims", "figures", "plotting", "predictions", "quantities", "readings", "study"]
