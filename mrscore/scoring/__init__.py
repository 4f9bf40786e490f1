"""mrscore.scoring."""
