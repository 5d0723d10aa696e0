"""Broken: interpret's second score is NaN, which json.dumps writes as the bare word NaN."""
from conforming import Server


class NanScore(Server):
    def interpret(self, request, call, question):
        scores = super().interpret(request, call, question)["scores"]
        scores[1] = float("nan")
        return {"scores": scores}


NanScore().serve()
