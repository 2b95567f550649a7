"""The project's fault campaign (``fma campaign faults``): >= 200 faults of every kind thrown at
one recorded blind-hover flight, and the figures that say how the graph took them (node
crashes, floor contacts, counted and uncounted lost messages, refused parameters, the
watchdog's switch latency in cycles). :mod:`.flight` runs it, :mod:`.figures` reduces it.
"""
from fma_sim.fault_campaign.flight import KINDS, run_campaign

__all__ = ['KINDS', 'run_campaign']
