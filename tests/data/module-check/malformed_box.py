"""Broken: propose's second box has 3 numbers."""
from conforming import Server


class ThreeNumberBox(Server):
    def propose(self, request, call):
        answer = super().propose(request, call)
        answer["boxes"][1] = answer["boxes"][1][:3]
        return answer


ThreeNumberBox().serve()
