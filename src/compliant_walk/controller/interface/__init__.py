"""What crosses the controller's boundary: the sensor reading, enums, diagnostics."""
