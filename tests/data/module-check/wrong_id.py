"""Broken: answers a request with interpret calls under another request's id."""
from conforming import Server


class WrongId(Server):
    def reply(self, request):
        answer = super().reply(request)
        if any(call["method"] == "interpret" for call in request["calls"]):
            answer["id"] = request["id"] + 100
        return answer


WrongId().serve()
