"""mrscore.metrics."""
