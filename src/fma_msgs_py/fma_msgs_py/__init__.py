"""Shared vocabulary of fma: topic names with their QoS (:mod:`.topics`), frames
(:mod:`.frames`), quaternion order (:mod:`.quaternion`), typed records
(:mod:`.records`) and their message conversions (:mod:`.conversions`), config
schema (:mod:`.config`) and the node process pattern (:mod:`.node_process`).
"""
