"""Broken: does not exit on the shutdown request, nor at the end of its input."""
import time
from conforming import Server


class IgnoresShutdown(Server):
    def serve(self):
        super().serve()
        time.sleep(3600)  # stopped by the client's SIGTERM


IgnoresShutdown().serve()
