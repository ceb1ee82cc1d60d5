"""The benchmark: metrics now; suites, the evaluation runner and the leaderboard next."""
