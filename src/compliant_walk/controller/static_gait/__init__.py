"""The static and quasi-dynamic gaits: the CoM reference (1a), the CoM regulator (1b), lift-off."""
