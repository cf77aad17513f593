"""LCM subscribers that survive bytes that are not their message type.

``LcmSubscriberSystem.Make`` decodes with the type's ``decode``, which raises on a
message of another type (a wrong fingerprint) or a truncated one; the exception
escapes ``Simulator.AdvanceTo`` and ends the run. On a shared LCM network anyone can
publish anything on a channel, so the bridge and the fake Husky subscribe through
:func:`MakeTolerantSubscriber` instead: such bytes become an
:class:`UndecodableMessage` on the subscriber's output, which the consumer drops and
counts like any other bad message.
"""

from __future__ import annotations

import dataclasses as dc
import struct
import zlib

from pydrake.systems.lcm import LcmSubscriberSystem, PySerializer


@dc.dataclass(frozen=True)
class UndecodableMessage:
    """Bytes that did not decode: their ``size`` and CRC-32 ``checksum`` (two
    different bad messages in a row are two messages)."""

    size: int
    checksum: int


class TolerantSerializer(PySerializer):
    """``PySerializer`` whose ``Deserialize`` yields an :class:`UndecodableMessage`
    instead of raising."""

    def Deserialize(self, buffer, abstract_value):
        try:
            message = self._lcm_type.decode(buffer)
        except (ValueError, struct.error):
            message = UndecodableMessage(len(buffer), zlib.crc32(buffer))
        abstract_value.set_value(message)


def MakeTolerantSubscriber(channel: str, lcm_type, lcm) -> LcmSubscriberSystem:
    """An ``LcmSubscriberSystem`` of ``lcm_type`` on ``channel`` whose output is the
    latest message, or an :class:`UndecodableMessage` if the latest bytes were not one."""
    return LcmSubscriberSystem(channel, TolerantSerializer(lcm_type), lcm)
