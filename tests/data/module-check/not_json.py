"""Broken: logs a line on stdout before its answer to a score call (stdout is the protocol's)."""
from conforming import Server


class LogsOnStdout(Server):
    def score(self, request, call):
        print("scoring %d boxes with vg.pt" % len(call["boxes"]), flush=True)
        return super().score(request, call)


LogsOnStdout().serve()
