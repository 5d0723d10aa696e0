"""Broken: never answers an ask call; it hangs until its input ends."""
import sys
from conforming import Server


class HangsOnAsk(Server):
    def ask(self, request, call):
        sys.stdin.read()  # blocks until the client closes our stdin
        sys.exit(0)


HangsOnAsk().serve()
