"""A small module server that conforms to runtime/PROTOCOL.md (version 1), and the base of the
broken servers beside it: each of those changes one method of Server to break one thing.

Its "models" are toys, deterministic and cheap: a box's VG score comes from where the box is (so
propose's scores are score's), a question names the box's position, and A-int's score comes from
the question and the answer. A wrapper of real checkpoints has the same shape: replace the four
module methods."""
import json
import sys


class Server:
    features = ["question_from"]

    def handshake(self):
        return {"hello": "imdial-modules", "protocol": 1, "modules": ["vg", "qgen", "aint"],
                "score": "mean-logprob", "name": type(self).__name__, "features": self.features}

    # ---- the modules ----------------------------------------------------------------------------
    def vg_score(self, dialogue, box):
        return -0.05 - ((box[0] + 2 * box[1]) % 89) / 40

    def propose(self, request, call):
        w, h = request["width"], request["height"]
        boxes = [[0.1 * w, 0.35 * h, 0.22 * w, 0.7 * h], [0.3 * w, 0.3 * h, 0.42 * w, 0.7 * h]]
        return {"boxes": boxes, "scores": [self.vg_score(call["dialogue"], b) for b in boxes]}

    def score(self, request, call):
        return {"scores": [self.vg_score(call["dialogue"], b) for b in call["boxes"]]}

    def ask(self, request, call):
        return {"questions": ["Do you want the object at x = %d?" % round(b[0]) for b in call["boxes"]]}

    def interpret(self, request, call, question):
        yes = call["answer"].lower().startswith("yes")
        return {"scores": [-0.1 - ((len(question) + round(b[0]) + yes) % 7) / 10 for b in call["boxes"]]}

    # ---- the protocol ---------------------------------------------------------------------------
    def results(self, request):
        out = []
        for call in request["calls"]:
            method = call["method"]
            if method == "interpret":
                ref = call.get("question_from")
                question = out[ref["call"]]["questions"][ref["box"]] if ref else call["question"]
                out.append(self.interpret(request, call, question))
            else:
                out.append(getattr(self, method)(request, call))
        return out

    def reply(self, request):
        return {"id": request["id"], "results": self.results(request)}

    def send(self, message):
        sys.stdout.write(json.dumps(message) + "\n")
        sys.stdout.flush()

    def serve(self):
        for line in sys.stdin:
            message = json.loads(line)
            if "hello" in message:
                self.send(self.handshake())
            elif "shutdown" in message:
                self.send({"bye": True})
                return
            else:
                self.send(self.reply(message))


if __name__ == "__main__":
    Server().serve()
