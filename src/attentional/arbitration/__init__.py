"""The competition between goals: the paper's rule and others, one file each.

Every rule implements :class:`~attentional.arbitration.base.ArbitrationRule`
and is registered in :data:`RULES` under its name; an agent is built with a
rule by name (``AttentionalAgent(..., rule="attention")``). To add a rule,
write one file with a subclass and call :func:`register_rule` for it (here,
for the shipped rules).
"""

from __future__ import annotations

from attentional.arbitration.attention import AttentionRule
from attentional.arbitration.base import ArbitrationRule, Decision
from attentional.arbitration.greatest_mass import GreatestMassNormRule, GreatestMassRule
from attentional.arbitration.joint import JointRule
from attentional.arbitration.negotiated_w import NegotiatedWRule
from attentional.arbitration.priority import PriorityRule
from attentional.arbitration.top_q import TopQRule
from attentional.errors import InputError, known_names, quoted

RULES: dict[str, type[ArbitrationRule]] = {}
"""The known rules, by name."""


def register_rule(rule: type[ArbitrationRule]) -> type[ArbitrationRule]:
    """Make a rule known under its ``name`` (usable as a class decorator)."""
    RULES[rule.name] = rule
    return rule


def check_rule(name: str, where: str = "rule") -> None:
    """Refuse a rule name that is not registered.

    Raises:
        InputError: ``WHERE: unknown rule 'NAME' (did you mean ...? known: ...)``.
    """
    if name not in RULES:
        raise InputError(where, f"unknown rule {quoted(name)}{known_names(name, sorted(RULES))}")


def make_rule(name: str) -> ArbitrationRule:
    """A fresh instance of the rule called ``name``.

    Raises:
        InputError: If no rule has that name.
    """
    check_rule(name)
    return RULES[name]()


for _rule in (
    AttentionRule,
    PriorityRule,
    TopQRule,
    GreatestMassRule,
    GreatestMassNormRule,
    NegotiatedWRule,
    JointRule,
):
    register_rule(_rule)

__all__ = [
    "RULES",
    "ArbitrationRule",
    "AttentionRule",
    "Decision",
    "GreatestMassNormRule",
    "GreatestMassRule",
    "JointRule",
    "NegotiatedWRule",
    "PriorityRule",
    "TopQRule",
    "check_rule",
    "make_rule",
    "register_rule",
]
