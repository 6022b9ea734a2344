"""A stand-in for the part of rclpy the book's example uses: a node whose
`spin` hands the subscriptions the messages a test put in `INBOX`, and
keeps what was published and logged, so the example runs as written
without ROS."""

from typing import Any, Callable, Generic, TypeVar

M = TypeVar("M")

INBOX: list[Any] = []
"""The messages `spin` delivers, in order."""
NODES: list["Node"] = []


class Logger:
    def __init__(self) -> None:
        self.lines: list[tuple[str, str]] = []

    def debug(self, message: str) -> None:
        self.lines.append(("debug", message))

    def info(self, message: str) -> None:
        self.lines.append(("info", message))

    def warning(self, message: str) -> None:
        self.lines.append(("warning", message))


class Publisher(Generic[M]):
    def __init__(self, topic: str) -> None:
        self.topic = topic
        self.sent: list[M] = []

    def publish(self, msg: M) -> None:
        self.sent.append(msg)


class Node:
    def __init__(self, name: str) -> None:
        self.name = name
        self.logger = Logger()
        self.publishers: dict[str, Publisher[Any]] = {}
        self.subscriptions: list[tuple[str, Callable[[Any], Any]]] = []

    def get_logger(self) -> Logger:
        return self.logger

    def create_publisher(self, msg_type: type[M], topic: str, qos: int) -> Publisher[M]:
        pub: Publisher[M] = Publisher(topic)
        self.publishers[topic] = pub
        return pub

    def create_subscription(self, msg_type: type[M], topic: str, callback: Callable[[M], Any], qos: int) -> None:
        self.subscriptions.append((topic, callback))


def init() -> None:
    NODES.clear()


def create_node(name: str) -> Node:
    node = Node(name)
    NODES.append(node)
    return node


def spin(node: Node) -> None:
    """Deliver every message of `INBOX`; an exception in a callback
    propagates, as in rclpy."""
    for msg in INBOX:
        for _, callback in node.subscriptions:
            callback(msg)
