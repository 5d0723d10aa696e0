"""imdial for Python: read and write IM-Dial files, boxes and the hit rule, validate and split,
the training examples of `imdial export`, `imdial eval`, and PROGrasp's runtime with modules
written in Python (imdial.modules). The functions call the libraries the `imdial` command calls,
so their results are the command's (README "Python")."""

from imdial._imdial import (  # noqa: F401
    Box, CloudRef, Dialogue, Error, ImageRef, IndexList, Intrinsics, QuantInfo, Record, Region,
    RegionList, Round, RoundList, Scene, SceneRegion, Turn,
    dequantize, dumps, evaluate, iou, is_hit, loads, quantize, read, read_image, split,
    training_examples, validate, write,
)
from imdial._imdial import run  # noqa: F401

__all__ = [
    "Box", "Error", "Record", "Region", "Round", "ImageRef", "CloudRef", "Intrinsics", "QuantInfo",
    "Scene", "SceneRegion", "Dialogue", "Turn",
    "read", "write", "loads", "dumps", "read_image",
    "iou", "is_hit", "quantize", "dequantize",
    "validate", "split", "training_examples", "evaluate", "run",
]
