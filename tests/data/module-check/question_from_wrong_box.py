"""Broken: lists question_from but takes the question of box 0 whatever box the reference names."""
from conforming import Server


class IgnoresTheBox(Server):
    def results(self, request):
        for call in request["calls"]:
            if "question_from" in call:
                call["question_from"]["box"] = 0
        return super().results(request)


IgnoresTheBox().serve()
