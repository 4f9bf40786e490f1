"""mrscore.maps."""
