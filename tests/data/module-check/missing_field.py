"""Broken: score's result spells its key "score" (the protocol's is "scores")."""
from conforming import Server


class MisspeltScores(Server):
    def score(self, request, call):
        return {"score": super().score(request, call)["scores"]}


MisspeltScores().serve()
