"""This paper's edition: its readings, the study of its figures, its quantities, its sentences
and claims, the predictions of its Sec. V, the figures and their plotting.
"""

from . import (
    claim_registry,
    claims,
    claims_analytic,
    claims_fe,
    claims_outlook,
    claims_waves,
    figures,
    plotting,
    predictions,
    quantities,
    readings,
    sentences,
    study,
)

__all__ = ["claim_registry", "claims", "claims_analytic", "claims_fe", "claims_outlook",
           "claims_waves", "figures", "plotting", "predictions", "quantities", "readings",
           "sentences", "study"]
