"""Foxglove channels of the scene, bound to one SDK context (a live server or an MCAP file).

Scene layers use the SDK's typed channels (``foxglove.SceneUpdate``,
``foxglove.FrameTransforms``, ``foxglove.Log``; protobuf encoded, the schemas the
Foxglove app draws without custom panels); the per-vehicle status is JSON with a JSON
schema (``fma.VehicleStatus``) for the Plot panel. Log times are sim time in ns, the
same time base as the bag's log times, so a scene MCAP lines up with its bag.
"""
from __future__ import annotations

from pathlib import Path

import foxglove
from foxglove import channels as fc
from foxglove import messages as fm

from fma_sim.viz.scene_builder import (ARENA, EVENTS, LAYERS, STATUS, STATUS_SCHEMA, TRANSFORMS,
                                       Frame)


def ns(t: float) -> int:
    return max(int(round(t * 1e9)), 0)


class SceneChannels:
    """Every channel of the scene for the given vehicles, in ``context``."""

    def __init__(self, vehicles: list[str], context: foxglove.Context | None = None) -> None:
        self.context = context or foxglove.Context()
        self.scenes = {topic: fc.SceneUpdateChannel(topic, context=self.context) for topic in LAYERS}
        self.transforms = fc.FrameTransformsChannel(TRANSFORMS, context=self.context)
        self.events = fc.LogChannel(EVENTS, context=self.context)
        self.status = {STATUS.format(vehicle=v): foxglove.Channel(
            STATUS.format(vehicle=v), schema=STATUS_SCHEMA, context=self.context) for v in vehicles}

    def has_sinks(self) -> bool:
        """Whether anybody (a client subscription, an MCAP file) takes any scene channel."""
        return (any(c.has_sinks() for c in self.scenes.values()) or self.transforms.has_sinks()
                or self.events.has_sinks() or any(c.has_sinks() for c in self.status.values()))

    def topics(self) -> list[str]:
        return [*self.scenes, TRANSFORMS, EVENTS, *self.status]

    def log_arena(self, update: fm.SceneUpdate, t: float) -> None:
        self.scenes[ARENA].log(update, log_time=ns(t))

    def log(self, frame: Frame) -> None:
        t = ns(frame.stamp)
        for topic, update in frame.scenes.items():
            self.scenes[topic].log(update, log_time=t)
        if frame.transforms is not None:
            self.transforms.log(frame.transforms, log_time=t)
        for topic, status in frame.status.items():
            channel = self.status.get(topic)
            if channel is not None:
                channel.log(status, log_time=t)
        for entry in frame.logs:
            self.events.log(entry, log_time=t)


def start_server(channels: SceneChannels, host: str, port: int, name: str = 'fma arena'):
    """A Foxglove WebSocket server for these channels (Capability.Time: sim time)."""
    from foxglove.websocket import Capability
    return foxglove.start_server(name=name, host=host, port=port, context=channels.context,
                                 capabilities=[Capability.Time])


def open_mcap(channels: SceneChannels, path: str | Path, overwrite: bool = False):
    """An MCAP writer recording these channels (close it, or use it as a context manager)."""
    return foxglove.open_mcap(path, allow_overwrite=overwrite, context=channels.context)
