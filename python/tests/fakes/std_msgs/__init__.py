"""A stand-in for std_msgs (see `rclpy` beside it)."""
