"""mrscore.runner."""
