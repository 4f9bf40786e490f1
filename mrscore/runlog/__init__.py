"""mrscore.runlog."""
