"""Broken: its handshake says protocol 2."""
from conforming import Server


class Protocol2(Server):
    def handshake(self):
        return dict(super().handshake(), protocol=2)


Protocol2().serve()
