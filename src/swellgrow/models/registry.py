"""The registry of models: ``MODELS`` by name, ``register`` and ``get_model``.

Every layer above finds a model here and asks it what it needs (``has_profiles``,
``supports_checkpoint``, ``resolves_diffusion``, its columns, ...; see
:class:`swellgrow.models.base.Model`) instead of comparing model names.  Adding a
model: one module with a class following that protocol, its scenario rules
(:func:`swellgrow.scenario.model_rules.add_model_rules`, which the scenario layer
below needs), and one ``register`` line below.
"""

from __future__ import annotations

from swellgrow.errors import ParameterError
from swellgrow.models.base import Model
from swellgrow.models.fem import FemModel
from swellgrow.models.spherical import SphericalModel
from swellgrow.models.uniform import UniformModel
from swellgrow.scenario.model_rules import MODEL_RULES

__all__ = ["MODELS", "get_model", "register"]

#: The registered models by name, in registration order.
MODELS: dict[str, Model] = {}


def register(model: Model) -> Model:
    """Add ``model`` under its ``name`` (a second model of the same name is refused)."""
    if not isinstance(model, Model):
        raise TypeError(f"{model!r} does not follow the swellgrow.models.base.Model protocol")
    if model.name in MODELS:
        raise ValueError(f"a model named {model.name!r} is already registered")
    if model.name not in MODEL_RULES:
        raise ValueError(
            f"model {model.name!r} has no scenario rules: add them with "
            "swellgrow.scenario.model_rules.add_model_rules"
        )
    MODELS[model.name] = model
    return model


def get_model(name: str) -> Model:
    """The model called ``name``, or ``ParameterError`` naming the known ones."""
    try:
        return MODELS[name]
    except (KeyError, TypeError):
        known = ", ".join(repr(n) for n in MODELS)
        raise ParameterError(f"model: unknown model {name!r} (known: {known})") from None


register(UniformModel())
register(SphericalModel())
register(FemModel())  # imports DOLFINx only when it runs (the fem extra)
