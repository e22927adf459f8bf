"""report_text: the training budget the page states, counted in frames and in renders, and the
comparison lines of the conclusions."""

from garmentnet.eval.conclusions import CONCLUSIONS
from garmentnet.eval.report_text import _budget, _comparison_line, parse_epochs


def test_budget_counts_steps_from_images_and_names_the_renders():
    epochs = parse_epochs("tshirt=16,dress=32,batch=32")
    one = {"garment": "tshirt", "n_train": 573}
    three = {"garment": "tshirt", "n_train": 1719, "draws": 3}
    assert (
        _budget(one, epochs) == "573 training frames, 288 optimizer steps (16 epochs of 18 batches)"
    )
    assert _budget(three, epochs) == (
        "1719 training images (573 frames × 3 renders), 864 optimizer steps (16 epochs of 54 batches)"
    )
    assert _budget({"garment": "other", "n_train": 10}, epochs) == "10 training frames"


def _result(**extra):
    two_views = next(c for c in CONCLUSIONS if c.key == "two_views").comparisons[0]
    return {"comparison": two_views, "a_mean": 1116.0, "b_mean": 1142.0, "difference": -26.0,
            "z": 0.47, "clusters": 37, "paper": None, "paper_gain": 28.0,
            "paper_ruled_out": False, "verdict": "inconclusive", "a_mse": 1116.0,
            "b_mse": 1142.0, **extra}  # fmt: skip


def test_an_inconclusive_line_says_how_many_sequences_would_resolve_it():
    line = _comparison_line(_result(sequences_to_resolve=677))
    assert line.endswith("about 677 test sequences would resolve it (37 here)")
    assert "would resolve" not in _comparison_line(_result(sequences_to_resolve=None))
