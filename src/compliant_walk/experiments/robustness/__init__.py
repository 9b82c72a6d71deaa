"""``compliant-walk robustness``: single-factor limits by bisection and randomised runs with
every factor drawn at once, on the sweep's executor; ``robustness.md`` with tables and plots."""
