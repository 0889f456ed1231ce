"""MCAP recorder, bag analysis, design analysis and experiments for the MIT direct-drive arm."""
