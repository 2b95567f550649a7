"""The arena as a Foxglove scene: pure scene building from fma records (no rclpy).

``scene_inputs`` turns messages (rclpy or rosbags, same field names) into the latest
state of every layer, ``scene_builder`` draws that state with the Foxglove SDK's
scene schemas, ``channels`` logs a frame to a live WebSocket server or an MCAP file.
"""
