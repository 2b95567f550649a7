"""Decode scene messages the way a Foxglove client does: from the schema it was sent with.

Protobuf channels carry a serialized ``FileDescriptorSet`` as their schema; the message
class is rebuilt from it with the ``protobuf`` library and decoded into a plain dict
(field names as in the schema). JSON channels are parsed as JSON. Used by the tests,
``fma bag scene --check`` and the CPU benchmark's client.
"""
from __future__ import annotations

import json
from functools import lru_cache
from typing import Any


@lru_cache(maxsize=64)
def _message_class(schema_name: str, schema_data: bytes) -> Any:
    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

    files = descriptor_pb2.FileDescriptorSet.FromString(schema_data)
    pool = descriptor_pool.DescriptorPool()
    for f in files.file:
        pool.Add(f)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(schema_name))


def decode(encoding: str, schema_name: str, schema_data: bytes, payload: bytes) -> dict[str, Any]:
    """A message as a dict; raises ``ValueError`` for an encoding it does not know."""
    if encoding == 'json':
        return json.loads(payload)
    if encoding == 'protobuf':
        from google.protobuf.json_format import MessageToDict

        cls = _message_class(schema_name, bytes(schema_data))
        return MessageToDict(cls.FromString(bytes(payload)), preserving_proto_field_name=True,
                             always_print_fields_with_no_presence=False)
    raise ValueError(f'cannot decode message encoding {encoding!r} (schema {schema_name})')
