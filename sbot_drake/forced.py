"""Forced updates the trial runner triggers at each control instant (controllers, grippers,
turrets): Drake's CalcForcedUnrestrictedUpdate, computed for every system of a group into a
scratch state before any is written, as simultaneous events would be.

Each system keeps one scratch context for that (no allocation per step); only discrete state
is copied, the only state these systems have.
"""
from __future__ import annotations


def update_together(systems, root_context) -> None:
    """Run the forced unrestricted update of every system in `systems` (leaf systems with
    discrete state only), each reading the state before any of them writes."""
    pending = []
    for system in systems:
        context = system.GetMyMutableContextFromRoot(root_context)
        scratch = getattr(system, "_forced_scratch", None)
        if scratch is None:
            scratch = system._forced_scratch = system.CreateDefaultContext()
        for group in range(context.num_discrete_state_groups()):
            scratch.get_mutable_discrete_state(group).SetFromVector(context.get_discrete_state(group).value())
        system.CalcForcedUnrestrictedUpdate(context, scratch.get_mutable_state())
        pending.append((context, scratch))
    for context, scratch in pending:
        for group in range(context.num_discrete_state_groups()):
            context.get_mutable_discrete_state(group).SetFromVector(scratch.get_discrete_state(group).value())
