"""mrscore.stats."""
