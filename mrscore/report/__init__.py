"""mrscore.report."""
