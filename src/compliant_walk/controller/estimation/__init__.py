"""Sensors -> estimate: kinematics, leg odometry, the weight and CoP-offset estimate."""
