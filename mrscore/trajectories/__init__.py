"""mrscore.trajectories."""
