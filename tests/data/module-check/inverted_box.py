"""Broken: propose's first box has its x corners swapped (x1 > x2)."""
from conforming import Server


class InvertedBox(Server):
    def propose(self, request, call):
        answer = super().propose(request, call)
        x1, y1, x2, y2 = answer["boxes"][0]
        answer["boxes"][0] = [x2, y1, x1, y2]
        return answer


InvertedBox().serve()
