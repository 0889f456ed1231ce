"""rosbag2-compatible MCAP bags without rclpy: writer, metadata.yaml, ros2msg schemas, recovery."""
from .errors import BagError
from .metadata import BagMetadata, QosDuration, QosProfileRecord, TopicSpec
from .msgdef import ros2msg_definition
from .recover import RecoveryReport, recover_bag
from .writer import BagWriter, WriterOptions

__all__ = ["BagError", "BagMetadata", "BagWriter", "QosDuration", "QosProfileRecord", "RecoveryReport",
           "TopicSpec", "WriterOptions", "recover_bag", "ros2msg_definition"]
