"""Named, reproducible experiments: bring the node graph up, run, record, stop, analyse."""
