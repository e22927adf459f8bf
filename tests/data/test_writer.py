"""The writer's bookkeeping: a sequence whose every frame was rejected still counts."""

from __future__ import annotations

import numpy as np

from garmentnet.data.format import ARRAY_SPEC, _resolve_shape, validate
from garmentnet.data.writer import DatasetWriter


def _shard(n: int, nb: int, views: int = 2, size: int = 2) -> dict:
    dims = {"V": views, "n": n, "nb": nb}
    arrays = {
        name: np.zeros((size, *_resolve_shape(trailing, dims)), dtype=dtype)
        for name, (dtype, trailing) in ARRAY_SPEC.items()
    }
    arrays["frame"] = np.arange(size, dtype=np.int32)
    arrays["root"][:] = np.eye(4)
    return arrays


def test_an_all_rejected_sequence_counts_and_is_not_redone(tmp_path):
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    template = {"vertices": v, "faces": np.array([[0, 1, 2]], np.int32),
                "body_vertices": v, "body_faces": np.array([[0, 1, 2]], np.int32)}  # fmt: skip
    writer = DatasetWriter(tmp_path / "ds", garment="tshirt", template=template)
    writer.write_shard("b00_m00", _shard(3, 3), {"rejected": {"stretch": 1}})
    assert not writer.has_shard("b00_m01")
    writer.write_empty("b00_m01", {"rejected": {"inside body": 16}})
    assert writer.has_shard("b00_m01")  # a resumed job skips it
    manifest = writer.finalize()
    assert manifest["rejected_frames"] == {"stretch": 1, "inside body": 16}
    assert manifest["empty_sequences"] == ["b00_m01"] and manifest["num_shards"] == 1
    assert len(validate(tmp_path / "ds")) == 2  # the dataset itself is untouched by the record
