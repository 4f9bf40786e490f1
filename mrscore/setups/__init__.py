"""mrscore.setups."""
