"""propose's scores are one sequence score for all its boxes, not each box's VG score (as an OFA
wrapper that returns the beam's score gets). With --declare the handshake still claims the
feature propose_vg_scores, which makes it a failure rather than a warning."""
import sys
from conforming import Server


class BeamScore(Server):
    features = Server.features + (["propose_vg_scores"] if "--declare" in sys.argv else [])

    def propose(self, request, call):
        answer = super().propose(request, call)
        answer["scores"] = [-0.02 for _ in answer["boxes"]]
        return answer


BeamScore().serve()
