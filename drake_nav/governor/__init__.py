"""The Explicit Reference Governor (paper §4.2, docs/design.md), without Drake.

* :mod:`~drake_nav.governor.parameters` — :class:`GovernorParameters`.
* :mod:`~drake_nav.governor.navigation_field` — the field ρ_NF (the five defects).
* :mod:`~drake_nav.governor.safety_margin` — prediction and the margins, Δ_T.
* :mod:`~drake_nav.governor.reference_governor` — the update of q_v, θ_v, stuck.

:class:`drake_nav.systems.ExplicitReferenceGovernor` wraps it as a Drake system.
"""

from drake_nav.governor.navigation_field import NavigationField
from drake_nav.governor.parameters import GovernorParameters
from drake_nav.governor.reference_governor import GovernorState, ReferenceGovernor
from drake_nav.governor.safety_margin import Margins, Prediction, SafetyMargin

__all__ = ["GovernorParameters", "GovernorState", "Margins", "NavigationField", "Prediction",
           "ReferenceGovernor", "SafetyMargin"]
