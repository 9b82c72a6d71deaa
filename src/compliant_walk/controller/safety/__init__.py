"""The safety layer: the sensor check and safe mode."""
