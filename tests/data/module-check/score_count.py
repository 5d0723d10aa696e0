"""Broken: score returns one score fewer than the boxes it was sent."""
from conforming import Server


class DropsAScore(Server):
    def score(self, request, call):
        return {"scores": super().score(request, call)["scores"][:-1]}


DropsAScore().serve()
