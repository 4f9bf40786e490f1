"""mrscore.leaderboard."""
