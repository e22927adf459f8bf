"""Why each of the paper's conclusions holds or not here: one sentence per conclusion of
``docs/results.md``, chosen by its verdicts and filled with its rows' numbers
(:mod:`garmentnet.eval.report_text` places them under each conclusion)."""

from __future__ import annotations

__all__ = ["REASONS"]


def _reason_pca(item, budget: str) -> str:
    r = item["results"][0] if item["results"] else None
    if r is None:
        return "not run."
    n = r["b"]["n_train"] // int(r["b"].get("draws", 1) or 1)  # distinct meshes
    if r["verdict"] == "undecided":
        return (
            f"the full-space head's mean is lower, but within two standard errors over "
            f"{r.get('clusters') or 'the'} test sequences; trained on {budget}. The PCA basis is "
            f"fitted on {n} training meshes, so it has at most {n} of the paper's l = 1000 components."
        )
    text = (
        f"the PCA basis is fitted on {n} training meshes, so it has at most {n} of the paper's "
        "l = 1000 components and spans only what those frames show; "
    )
    if r["verdict"] == "holds":
        return text + "the full-space head, which has no such limit, is better, as in the paper."
    return text + (
        f"the full-space head, trained here on {budget}, is under-trained, "
        "while the PCA head has ~20× fewer outputs to fit: with this little data and training "
        "the low-dimensional target is easier, the opposite of the paper's 100k-sample regime."
    )


def _reason_generic(what: str, reversed_why: str = "", holds: str = " — as on the paper's data."):
    """``what``: the paper's mechanism; ``reversed_why``: the likeliest reason when our data
    reverses the conclusion (a format string over ``a``/``b``, the two rows)."""

    def reason(item, budget: str) -> str:
        verdicts = [x["verdict"] for x in item["results"]]
        if all(v == "holds" for v in verdicts):
            return what + holds
        reversed_ = [x for x in item["results"]
                     if x["verdict"] == "does not hold" and not x.get("paper_ruled_out")]  # fmt: skip
        smaller = [x for x in item["results"] if x.get("paper_ruled_out")]
        r = reversed_[0] if reversed_ else item["results"][0]
        if not reversed_:
            where = " (where it holds). Elsewhere" if "holds" in verdicts else ". Here"
            if smaller:
                names = ", ".join(f"`{x['comparison'].expected_better}`" for x in smaller)
                return (
                    f"{what}{where} the difference is within two standard errors of zero and the "
                    f"paper's gain is outside them ({names}): "
                    f"trained on {budget}, the effect is smaller than on the paper's data, if "
                    "there is one."
                )  # fmt: skip
            return (
                f"{what}{where} the difference is within two standard errors: trained on "
                f"{budget}, the rows are not yet told apart by this test set; the paper's margins "
                "came from ~100k samples and up to 100 epochs."
            )
        extra = reversed_why.format(a=r["a"], b=r["b"]) if reversed_why else ""
        return (
            f"{what}. Here it goes the other way for {r['comparison'].garment} "
            f"(`{r['comparison'].expected_better}` vs `{r['comparison'].other}`). Likeliest "
            f"reason: training length — {budget}, orders of magnitude less than the paper's. "
            + extra
        )

    return reason


def _reason_gfb(item, budget: str) -> str:
    ratios = [
        (r["a"]["mse_mean"] / r["a"]["baseline_mse"], r["b"]["mse_mean"] / r["b"]["baseline_mse"])
        for r in item["results"]
        if r["a"]["baseline_mse"] > 0 and r["b"]["baseline_mse"] > 0
    ]
    text = (
        "GfB is given the test frame's posed body and predicts offsets from it; GfG predicts "
        "offsets from the rest-pose template, so its network must also recover the pose from the "
        "image. The lower raw MSE is largely that given body"
    )
    if ratios:
        a, b = ratios[0]
        text += (
            f": against each representation's own blind baseline GfB reaches {a:.2f} and GfG "
            f"{b:.2f}, so " + ("GfB's network also adds more." if a < b else
                               "GfG's network learned more from the image; GfB's is close to its baseline.")
        )  # fmt: skip
    return text + (
        f" Trained on {budget}. The GfB rows use the paper's anchor, each garment vertex's "
        "closest body vertex of the same frame; found on the true garment, it tells the model "
        "where the cloth is, so their blind baseline is low and NCS suffers where the anchor "
        "switches between neighbouring vertices. This project's variant, a fixed blend of the 64 "
        "reference-body vertices nearest each garment vertex, is a row of its own: GfB(blend)."
    )


REASONS = {
    "full_vs_pca": _reason_pca,
    "rgb_vs_silhouette": _reason_generic(
        "shading shows folds and the arms' overlap that a silhouette hides",
        "Early in training the outline carries most of the error and a silhouette is that signal "
        "alone; shading is further variance the network has not learned to use yet (with RGB its "
        "NCS is {a[ncs_mean]:.3f} against {b[ncs_mean]:.3f}: the shading already helps the "
        "surface orientation, if not the positions).",
    ),
    "normals_ncs": _reason_generic(
        "the normal term rewards face orientation directly, which MSE weighs little for small folds",
        "A second suspect is the term's weight: λ = 0.01 was set against the normalized-offset "
        "MSE (the paper's λ = 1000 is for metres) and never tuned.",
    ),
    "two_views": _reason_generic(
        "the back view shows what the front view occludes",
        "The late-fusion model has a second, separate SqueezeNet tower and the same number of "
        "steps: an under-trained back tower adds noise to the max-pooled features "
        "(MSE / blind baseline {a[mse_mean]:.0f} / {a[baseline_mse]:.0f} with two views, "
        "{b[mse_mean]:.0f} / {b[baseline_mse]:.0f} with one).",
    ),
    "channel_concat": _reason_generic(
        "stacking both views as channels makes the first convolution mix pixels that do not "
        "correspond, where late fusion compares features"
    ),
    "gfb_vs_gfg": _reason_gfb,
    "compact_head": _reason_generic(
        "the low-rank decoder starts at the PCA basis of the training meshes (the mean shape and "
        "its main modes) and has 25× fewer weights to fit than the 159 M-parameter flatten layer",
        holds=" — this project's claim holds on this data.",
    ),
}
