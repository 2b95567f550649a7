"""rclpy nodes: thin adapters around the core."""
