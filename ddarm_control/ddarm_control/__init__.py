"""Per-joint servo nodes and the trajectory commander of the MIT direct-drive arm."""
