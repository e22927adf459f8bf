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


def test_the_rebuild_line_names_the_renders_per_frame():
    from garmentnet.eval.report_text import _how_to_rebuild

    one, three = "\n".join(_how_to_rebuild("repro")), "\n".join(_how_to_rebuild("repro", 3))
    assert "`make reproduce`" in one and "DRAWS" not in one
    assert "`DRAWS=3 make reproduce`" in three and "synth.rerender --draws 3" in three
