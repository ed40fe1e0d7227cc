"""``--no-friction``: a sweep plan whose base mechanism has every friction key left out."""
from __future__ import annotations

from dataclasses import replace

from .plan import SweepPlan


def without_friction(plan: SweepPlan) -> SweepPlan:
    """The plan with every friction key left out of the base mechanism (``--no-friction``);
    its fingerprint says so, so a folder of the lossy sweep is not resumed by it."""
    import copy
    base = copy.deepcopy(plan.context.base)
    for g in (base.get("gears") or {}).values():
        if isinstance(g, dict):
            g.pop("friction", None)
            g.pop("efficiency", None)
    for j in (base.get("joints") or {}).values():
        if isinstance(j, dict) and isinstance(j.get("bearing"), dict):
            j["bearing"].pop("friction", None)
    for a in (base.get("actuators") or {}).values():
        if isinstance(a, dict):
            a.pop("friction", None)
    base.pop("friction_speed_scale", None)
    return replace(plan, context=replace(plan.context, base=base),
                   mechanism=plan.mechanism.without_friction(),
                   fingerprint=plan.fingerprint + ":no-friction")
