"""A weighted sum of named loss terms, each reading what it needs from one batch mapping.

Every loss module declares ``inputs``: a mapping from its ``forward`` argument to a key of the
batch (``optional_inputs`` lists the arguments it can do without). The standard keys are

    pred_vertices, target_vertices  (B, V, 3)   VertexMSE, NormalTerm
    faces                           (F, 3)      NormalTerm
    pred_coeffs, target_coeffs      (B, l)      WeightedPCAL1
    pca_weights                     (l,)        WeightedPCAL1

so Eq. 3 ("MSE + normalsExp") is::

    CompositeLoss({"mse": VertexMSE(), "normals": (NormalTerm(lam=1000, k=3, exponent=3), 1.0)})
    total, parts = loss(pred_vertices=p, target_vertices=t, faces=f)

A term is given as a module (weight 1), a ``(module, weight)`` pair, or a mapping
``{"module": m, "weight": w, "inputs": {arg: key}}`` — the form a Hydra config instantiates
(``module: {_target_: garmentnet.losses.NormalTerm, ...}``); ``inputs`` overrides keys.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import torch
from torch import nn

__all__ = ["CompositeLoss"]


def _parse_term(name: str, spec: Any) -> tuple[nn.Module, float, dict[str, str]]:
    inputs: Mapping[str, str] | None = None
    if isinstance(spec, nn.Module):
        module, weight = spec, 1.0
    elif isinstance(spec, Mapping):
        unknown = set(spec) - {"module", "weight", "inputs"}
        if "module" not in spec or unknown:
            raise ValueError(
                f"loss term {name!r}: expected keys module, weight, inputs; got {sorted(spec)}"
            )
        module, weight, inputs = spec["module"], spec.get("weight", 1.0), spec.get("inputs")
    elif isinstance(spec, tuple | list) and len(spec) == 2:
        module, weight = spec
    else:
        raise ValueError(f"loss term {name!r}: expected a module, (module, weight) or mapping")
    if not isinstance(module, nn.Module):
        raise ValueError(f"loss term {name!r}: {type(module).__name__} is not an nn.Module")
    if not hasattr(module, "inputs"):
        raise ValueError(f"loss term {name!r}: {type(module).__name__} declares no `inputs`")
    keys = dict(module.inputs)
    if inputs is not None:
        extra = set(inputs) - set(keys)
        if extra:
            raise ValueError(f"loss term {name!r}: {type(module).__name__} has no input {extra}")
        keys.update(inputs)
    return module, float(weight), keys


class CompositeLoss(nn.Module):
    """``total = Σ_name weight_name · term_name(batch)``.

    Args:
        terms: name -> module | (module, weight) | {"module", "weight", "inputs"}.

    ``forward(batch=None, **fields)`` takes a mapping and/or keyword tensors and returns
    ``(total, {name: unweighted value})``; a missing required key raises ValueError.
    """

    def __init__(self, terms: Mapping[str, Any]) -> None:
        super().__init__()
        if not terms:
            raise ValueError("CompositeLoss needs at least one term")
        parsed = {str(n): _parse_term(str(n), s) for n, s in terms.items()}
        self.terms = nn.ModuleDict({n: m for n, (m, _, _) in parsed.items()})
        self.weights = {n: w for n, (_, w, _) in parsed.items()}
        self.keys = {n: k for n, (_, _, k) in parsed.items()}

    @property
    def required_keys(self) -> set[str]:
        """Batch keys some term cannot do without."""
        return {
            key
            for name, module in self.terms.items()
            for arg, key in self.keys[name].items()
            if arg not in getattr(module, "optional_inputs", ())
        }

    def forward(
        self, batch: Mapping[str, Any] | None = None, **fields: Any
    ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        data = {**(batch or {}), **fields}
        total: torch.Tensor | None = None
        parts: dict[str, torch.Tensor] = {}
        for name, module in self.terms.items():
            kwargs = {}
            for arg, key in self.keys[name].items():
                if key in data and data[key] is not None:
                    kwargs[arg] = data[key]
                elif arg not in getattr(module, "optional_inputs", ()):
                    raise ValueError(f"loss term {name!r} needs {key!r}; batch has {sorted(data)}")
            value = module(**kwargs)
            parts[name] = value
            weighted = self.weights[name] * value
            total = weighted if total is None else total + weighted
        assert total is not None  # at least one term, checked in __init__
        return total, parts

    def extra_repr(self) -> str:
        return ", ".join(f"{n}: weight={w}" for n, w in self.weights.items())
