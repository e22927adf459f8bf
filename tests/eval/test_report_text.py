"""report_text: the training budget the page states, counted in frames and in renders."""

from garmentnet.eval.report_text import _budget, parse_epochs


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
