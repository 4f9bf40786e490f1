"""mrscore.adapters."""
