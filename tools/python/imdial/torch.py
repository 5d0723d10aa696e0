"""PyTorch Datasets of the three PROGrasp modules' training examples.

Each item is what `imdial export MODULE` writes for one example, with the image decoded:

    {"image": uint8 tensor H x W x 3 (RGB, the original pixels: no resizing),
     "source": encoder text, "target": decoder text,
     "id", "split", "round", "index", "boxes", "bins", "image_size"}

`collate` batches items into a dict of lists (images differ in size, and each trainer resizes and
normalises as its model wants: OFA to 512 x 512, for instance). Use it as the DataLoader's
collate_fn; workers decode images in parallel.
"""

import torch
import torch.utils.data

import imdial


class _ExampleDataset(torch.utils.data.Dataset):
    module = ""

    def __init__(self, records, *, dataset=None, image_root=None, prompts="reference", bins=1000,
                 quant=None, compat="none", clip=False):
        """records: an IM-Dial file, or imdial.Record objects (dataset: the file their relative
        image paths resolve against). The other arguments are `imdial export`'s options."""
        self.rows = imdial.training_examples(records, self.module, prompts=prompts, bins=bins, quant=quant,
                                             compat=compat, clip=clip, dataset=dataset, image_root=image_root)

    def __len__(self):
        return len(self.rows)

    def __getitem__(self, i):
        row = self.rows[i]
        item = {k: row[k] for k in ("id", "split", "round", "index", "source", "target", "boxes", "bins", "image_size")}
        item["image"] = torch.from_numpy(imdial.read_image(row["image"]))
        return item


class VGDataset(_ExampleDataset):
    """Visual grounding: the dialogue so far -> the candidate boxes' location tokens."""
    module = "vg"


class QGenDataset(_ExampleDataset):
    """Question generation: the dialogue and a region's tokens -> the question."""
    module = "qgen"


class AIntDataset(_ExampleDataset):
    """Answer interpretation: a question and the target's tokens -> the answer."""
    module = "aint"


class EvalDataset(_ExampleDataset):
    """The evaluation rows of val and the test splits (the eval file of `imdial export`)."""
    module = "eval"


def collate(batch):
    """A list of items -> one dict of lists (images stay separate tensors: their sizes differ)."""
    return {key: [item[key] for item in batch] for key in batch[0]} if batch else {}


__all__ = ["VGDataset", "QGenDataset", "AIntDataset", "EvalDataset", "collate"]
