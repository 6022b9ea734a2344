"""`std_msgs/String`, as rclpy makes it: `data` is "" by default."""


class String:
    def __init__(self, data: str = "") -> None:
        self.data = data

    def __repr__(self) -> str:
        return f"String(data={self.data!r})"
