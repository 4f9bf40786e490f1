"""mrscore.sim."""
