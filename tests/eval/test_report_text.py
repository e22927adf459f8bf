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
            "paper_ruled_out": False, "verdict": "undecided", "a_mse": 1116.0,
            "b_mse": 1142.0, "a": {"head": "lowrank", "seeds": 3},
            "b": {"head": "lowrank", "seeds": 3}, "seeds": 3, **extra}  # fmt: skip


def test_an_undecided_line_says_how_many_sequences_would_resolve_it():
    line = _comparison_line(_result(sequences_to_resolve=677))
    assert line.endswith("about 677 test sequences would decide it (37 sequences and 3 seeds here)")
    assert "would decide" not in _comparison_line(_result(sequences_to_resolve=None))
    seeds = _comparison_line(_result(sequences_to_resolve=None, seeds_to_resolve=9))
    assert "about 9 seeds per row would decide it" in seeds
    both = _comparison_line(_result(sequences_to_resolve=None, scale_to_resolve=2.5))
    assert "about 93 test sequences and 8 seeds together would decide it" in both
