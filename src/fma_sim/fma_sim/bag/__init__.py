"""Bag helpers of fma (pure Python, no rclpy): rosbag2 version-9 directories with MCAP storage.

:mod:`.writer` wraps ``rosbags.rosbag2.Writer`` (typestore ``ROS2_JAZZY``, offered QoS per topic,
``custom_data`` with the recorder's wall/sim time span); :mod:`.reader` decodes a bag per topic and
reads its metadata.
"""
from fma_sim.bag.reader import BagInfo, TopicInfo, bag_info, read_messages
from fma_sim.bag.writer import BagWriter, QosSpec, TimeSpan

__all__ = ['BagInfo', 'BagWriter', 'QosSpec', 'TimeSpan', 'TopicInfo', 'bag_info',
           'read_messages']
