"""ROS-free algorithms (never import rclpy here)."""
