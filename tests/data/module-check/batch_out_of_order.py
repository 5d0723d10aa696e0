"""Broken: in a batch of score then interpret, answers the two in the wrong order (both are one
score per box, so only their values give it away)."""
from conforming import Server


class SwapsScoreAndInterpret(Server):
    def results(self, request):
        out = super().results(request)
        methods = [call["method"] for call in request["calls"]]
        if methods[:2] == ["score", "interpret"]:
            out[0], out[1] = out[1], out[0]
        return out


SwapsScoreAndInterpret().serve()
