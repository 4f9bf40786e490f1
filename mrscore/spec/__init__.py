"""mrscore.spec."""
