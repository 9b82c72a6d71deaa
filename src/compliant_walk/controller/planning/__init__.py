"""The gait sequencer (phases, touchdown, lift-off) and the leg-geometry-derived settings."""
