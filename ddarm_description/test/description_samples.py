"""Shared test helpers of ddarm_description (a unique module name: pytest prepends test dirs)."""
from ddarm_description.report import sample_configurations


def random_configurations(arm, count, seed=0):
    return sample_configurations(arm, count, seed)
