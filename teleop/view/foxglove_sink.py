"""View messages onto Foxglove channels, every channel reaching a client that subscribes the
moment it is advertised.

The Foxglove SDK (0.30) sends a new channel's advertisement to a connected client before it
records the channel as advertised to that client: a client that subscribes at once (Foxglove with
a saved layout does) can be answered "Unknown channel ID" and never get the channel. So a channel
that has no subscriber :data:`RECHECK_S` after it was made is advertised once more, as a new
channel (closed and made again): a client that was refused subscribes to it then. The new
advertisement can meet the same race, so this repeats every :data:`RECHECK_S` up to
:data:`READVERTISE_MAX` times; a channel nobody wants is then left alone.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from foxglove import Channel, Context, Schema

if TYPE_CHECKING:
    from teleop.view.topics import ViewMessage

RECHECK_S = 1.0  # log time s after which a new channel without subscribers is advertised again
READVERTISE_MAX = 4  # advertisements again at most, a channel


class FoxgloveSink:
    """Logs :class:`ViewMessage` s on Foxglove channels of one context, a channel per topic."""

    def __init__(self, context: Context) -> None:
        self.context = context
        self.channels: dict[str, Channel] = {}
        self.counts: dict[str, int] = {}
        self.readvertised: dict[str, int] = {}  # topic -> times advertised again
        self._made_ns: dict[str, int] = {}  # topic -> when its channel was made, until it is served

    def log(self, m: ViewMessage) -> None:
        channel = self.channels.get(m.topic)
        if channel is None:
            channel = self._make(m)
        elif m.topic in self._made_ns and m.log_time_ns - self._made_ns[m.topic] >= RECHECK_S * 1e9:
            again = self.readvertised.get(m.topic, 0)
            if channel.has_sinks() or again == READVERTISE_MAX:
                del self._made_ns[m.topic]
            else:
                channel.close()
                channel = self._make(m)
                self.readvertised[m.topic] = again + 1
        channel.log(m.data, log_time=m.log_time_ns)
        self.counts[m.topic] = self.counts.get(m.topic, 0) + 1

    def _make(self, m: ViewMessage) -> Channel:
        schema = Schema(name=m.schema_name, encoding=m.schema_encoding, data=m.schema_data)
        channel = Channel(
            m.topic, schema=schema, message_encoding=m.message_encoding, context=self.context
        )
        self.channels[m.topic] = channel
        self._made_ns[m.topic] = m.log_time_ns
        return channel
