"""imdial.torch: the three modules' Datasets through a torch DataLoader with two workers."""

import numpy
import pytest
import torch
import torch.utils.data

import imdial
import imdial.torch


@pytest.mark.parametrize("dataset_class,module", [(imdial.torch.VGDataset, "vg"), (imdial.torch.QGenDataset, "qgen"),
                                                  (imdial.torch.AIntDataset, "aint")])
def test_a_dataloader_with_two_workers_yields_every_example_with_its_image(sample, dataset_class, module):
    dataset = dataset_class(sample["dataset"])
    rows = imdial.training_examples(sample["dataset"], module)
    assert len(dataset) == len(rows) > 0
    loader = torch.utils.data.DataLoader(dataset, batch_size=4, num_workers=2, collate_fn=imdial.torch.collate)
    seen = 0
    images = {}
    for batch in loader:
        assert set(batch) >= {"image", "source", "target", "id", "round", "boxes"}
        for image, source, target, row in zip(batch["image"], batch["source"], batch["target"], rows[seen:]):
            assert (source, target) == (row["source"], row["target"])
            assert image.dtype == torch.uint8 and list(image.shape) == [row["image_size"][1], row["image_size"][0], 3]
            if row["image"] not in images:
                images[row["image"]] = imdial.read_image(row["image"])
            assert numpy.array_equal(image.numpy(), images[row["image"]])
            seen += 1
    assert seen == len(rows)


def test_the_datasets_take_records_in_memory_and_exports_options(sample):
    records = imdial.read(sample["dataset"])
    a = imdial.torch.VGDataset(records, dataset=sample["dataset"])
    b = imdial.torch.VGDataset(sample["dataset"], compat="reference")
    assert len(a) == len(b)
    assert a[0]["target"] != b[0]["target"] or a[0]["source"] != b[0]["source"]  # floor vs round, prompts repaired
    assert imdial.torch.collate([]) == {}
