"""Forces -> torques: eq. (6), the trunk moment (eqs. 4-5), the trunk yaw reference."""
